#include "core/chi2.h"

#include <gtest/gtest.h>

namespace sirvio {
namespace {

TEST(Chi2Test, QuantilesMatchTables) {
  EXPECT_NEAR(chi2Quantile(1, 0.95), 3.841458820694124, 1e-8);
  EXPECT_NEAR(chi2Quantile(2, 0.95), 5.991464547107979, 1e-8);
  EXPECT_NEAR(chi2Quantile(3, 0.95), 7.814727903251178, 1e-8);
  EXPECT_NEAR(chi2Quantile(3, 0.025), 0.2157952826238981, 1e-8);
  EXPECT_NEAR(chi2Quantile(3, 0.975), 9.348403604496145, 1e-8);
  EXPECT_NEAR(chi2Quantile(60, 0.99), 88.37941902067919, 1e-6);
  EXPECT_NEAR(chi2Cdf(2, 5.991464547107979), 0.95, 1e-12);
}

}  // namespace
}  // namespace sirvio
