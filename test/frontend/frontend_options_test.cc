#include "frontend/frontend_options.h"

#include <gtest/gtest.h>

#include <string>

#include "core/config.h"
#include "core/error.h"

namespace sirvio {
namespace {

TEST(FrontendOptions, ShippedConfigsReadAndValidate) {
  for (const char* name : {"mahd.yaml", "euroc.yaml"}) {
    const auto config = ConfigFile::load(std::string(SIRVIO_SOURCE_DIR) + "/config/" + name);
    FrontendOptions o;
    EXPECT_NO_THROW(config.read("frontend", o)) << name;
    EXPECT_NO_THROW(o.validate(name));
    EXPECT_EQ(o.fast_threshold, 20);
    EXPECT_DOUBLE_EQ(o.ransac_threshold_px, 0.3);
    EXPECT_DOUBLE_EQ(o.ransac_confidence, 0.99);
    EXPECT_EQ(o.min_track_length, 10);
    EXPECT_EQ(o.selector.window, 9);
  }
}

TEST(FrontendOptions, PrintedConfigReadsBack) {
  FrontendOptions o;
  o.fast_threshold = 33;
  o.selector.lookahead = 7;
  o.selector.threshold = 123.5;
  o.selector.enabled = false;
  FrontendOptions back;
  ConfigFile::fromString(printConfig("frontend", o)).read("frontend", back);
  EXPECT_EQ(back.fast_threshold, 33);
  EXPECT_EQ(back.selector.lookahead, 7);
  EXPECT_DOUBLE_EQ(back.selector.threshold, 123.5);
  EXPECT_FALSE(back.selector.enabled);
}

TEST(FrontendOptions, BadValuesAreErrors) {
  FrontendOptions o;
  EXPECT_THROW(ConfigFile::fromString("frontend: {ransac_confidence: 1.0}").read("frontend", o),
               Error);
  EXPECT_THROW(ConfigFile::fromString("frontend: {selector: {lookahead: 0}}").read("frontend", o),
               Error);
  EXPECT_THROW(ConfigFile::fromString("frontend: {fast_treshold: 20}").read("frontend", o), Error);
  FrontendOptions even;
  even.selector.window = 10;
  EXPECT_THROW(even.validate(), Error);
  EXPECT_THROW(
      ConfigFile::fromString("frontend: {drift_correction: {scale_step: 0.9}}").read("frontend", o),
      Error);
  EXPECT_THROW(ConfigFile::fromString("frontend: {drift_correction: {min_correlation: 1.5}}")
                   .read("frontend", o),
               Error);
  FrontendOptions even_patch;
  even_patch.drift_correction.patch_size = 20;
  EXPECT_THROW(even_patch.validate(), Error);
  FrontendOptions even_blur;
  even_blur.drift_correction.gauss_filter_size = 4;
  EXPECT_THROW(even_blur.validate(), Error);
}

TEST(FrontendOptions, ShippedDriftCorrectionSettings) {
  FrontendOptions mahd, euroc;
  ConfigFile::load(std::string(SIRVIO_SOURCE_DIR) + "/config/mahd.yaml").read("frontend", mahd);
  ConfigFile::load(std::string(SIRVIO_SOURCE_DIR) + "/config/euroc.yaml").read("frontend", euroc);
  EXPECT_TRUE(mahd.drift_correction.enabled);
  EXPECT_EQ(mahd.drift_correction.patch_size, FrontendOptions{}.drift_correction.patch_size);
  EXPECT_DOUBLE_EQ(mahd.drift_correction.max_scale, FrontendOptions{}.drift_correction.max_scale);
  EXPECT_FALSE(euroc.drift_correction.enabled);  // not measured on EuRoC
}

}  // namespace
}  // namespace sirvio
