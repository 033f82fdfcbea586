// libFuzzer target: config_from_yaml (the YAML document of --config FILE.yaml).
// Property: a document that is accepted prints (to_yaml) to text that reads back to the same config.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_common.hpp"
#include "planemap/config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  planemap::fuzz::run_one([&] {
    const planemap::PlanemapConfig config = planemap::config_from_yaml(text, "fuzz.yaml");
    const std::string printed = planemap::to_yaml(config);
    std::string reprinted;
    try {
      reprinted = planemap::to_yaml(planemap::config_from_yaml(printed, "fuzz.yaml (printed back)"));
    } catch (const planemap::Error& e) {
      std::fprintf(stderr, "fuzz: to_yaml of an accepted config does not read back: %s\n", e.what());
      std::abort();
    }
    planemap::fuzz::require(reprinted == printed, "to_yaml(config_from_yaml(to_yaml(c))) != to_yaml(c)");
  });
  return 0;
}
