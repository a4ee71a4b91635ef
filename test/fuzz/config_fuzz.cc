// The config loader (core/config.h) with every module's options on main: the sections
// "sensors" (SensorOptions, validate()), "sim" (SimOptions) and "frontend" (FrontendOptions,
// validate()). The bytes are the YAML text. Unknown keys, wrong types, out-of-range values,
// deep nesting, huge numbers, NaN and inf must all end in sirvio::Error. What reads must
// print as YAML that reads back to the same options (printed twice, the same text), and
// every number it holds is finite.
#include <cmath>

#include "core/config.h"
#include "core/sensor_options.h"
#include "frontend/frontend_options.h"
#include "sim/simulation.h"
#include "test/fuzz/fuzz_support.h"

using namespace sirvio;

namespace {

// Collects every number an options struct holds, through the same visit() the loader uses.
struct NumberCollector {
  std::vector<double> numbers;
  void field(const char*, double v, const char*, Check = Check::any()) { numbers.push_back(v); }
  void field(const char*, int v, const char*, Check = Check::any()) { numbers.push_back(v); }
  void field(const char*, uint64_t, const char*, Check = Check::any()) {}
  void field(const char*, bool, const char*, Check = Check::any()) {}
  void field(const char*, const std::string&, const char*, Check = Check::any()) {}
  template <int N>
  void field(const char*, const Eigen::Matrix<double, N, 1>& v, const char*, Check = Check::any()) {
    numbers.insert(numbers.end(), v.data(), v.data() + N);
  }
  void field(const char*, const std::vector<double>& v, const char*, Check = Check::any()) {
    numbers.insert(numbers.end(), v.begin(), v.end());
  }
  void field(const char*, const Eigen::Isometry3d& T, const char*, Check = Check::any()) {
    FUZZ_EXPECT(fuzz::isRigid(T), "a transform of the config is not rigid");
  }
  template <class Options>
  void section(const char*, Options& options) {
    options.visit(*this);
  }
};

template <class Options, class Validate>
void checkSection(const ConfigFile& config, const char* section, Validate validate) {
  Options options;
  if (!fuzz::readsOrRejects([&] {
        config.read(section, options);
        validate(options);
      }, config.file()))
    return;
  NumberCollector numbers;
  options.visit(numbers);
  for (double v : numbers.numbers) FUZZ_EXPECT(std::isfinite(v), "a config number is not finite");
  const std::string printed = printConfig(section, options);
  Options back;
  const bool reads = fuzz::readsOrRejects([&] {
    ConfigFile::fromString(printed, "<printed>").read(section, back);
    validate(back);
  });
  FUZZ_EXPECT(reads, std::string("printed options do not read back:\n") + printed);
  FUZZ_EXPECT(printConfig(section, back) == printed,
              std::string("options do not read back unchanged:\n") + printed);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::optional<ConfigFile> config;
  if (!fuzz::readsOrRejects([&] { config.emplace(ConfigFile::fromString(text, "fuzz.yaml")); },
                            "fuzz.yaml"))
    return 0;
  checkSection<SensorOptions>(*config, "sensors",
                              [](const SensorOptions& o) { o.validate("fuzz.yaml"); });
  checkSection<sim::SimOptions>(*config, "sim", [](const sim::SimOptions&) {});
  checkSection<FrontendOptions>(*config, "frontend",
                                [](const FrontendOptions& o) { o.validate("fuzz.yaml"); });
  return 0;
}
