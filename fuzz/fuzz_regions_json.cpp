// libFuzzer target: regions_from_json (the regions contract, docs/formats.md).
// Property: a document that is accepted serializes (to_json) to text that parses back and
// serializes to the same text.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_common.hpp"
#include "planemap/regions.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  planemap::fuzz::run_one([&] {
    const planemap::RegionsDocument document = planemap::regions_from_json(text, "fuzz.json");
    const std::string printed = planemap::to_json(document);
    std::string reprinted;
    try {
      reprinted = planemap::to_json(planemap::regions_from_json(printed, "fuzz.json (printed back)"));
    } catch (const planemap::Error& e) {
      std::fprintf(stderr, "fuzz: to_json of an accepted document does not parse back: %s\n", e.what());
      std::abort();
    }
    planemap::fuzz::require(reprinted == printed, "to_json(regions_from_json(to_json(d))) != to_json(d)");
  });
  return 0;
}
