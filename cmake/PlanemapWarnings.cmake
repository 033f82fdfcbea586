# Warnings for planemap's own targets only; third-party headers are included as SYSTEM.
function(planemap_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow
                         -Wnon-virtual-dtor -Wold-style-cast -Woverloaded-virtual
                         # GCC 12 reports false -Wrestrict positives inside std::string (GCC bug 105329);
                         # clang (the fuzz preset) has no such warning and refuses the option.
                         $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)
  if(PLANEMAP_WARNINGS_AS_ERRORS)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()
