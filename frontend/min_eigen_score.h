#pragma once

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

// The range-feature corner score (paper, eq. of the spatial gradient matrix G; Bouguet 2000):
//
//   G = Σ_{w×w window} [Ix²  IxIy; IxIy  Iy²],   score = λ_min(G)
//
// with Ix, Iy the 3×3 Sobel derivatives divided by 8, i.e. grey levels per pixel, so that
// the score does not depend on the kernel's gain. This is cv::cornerMinEigenVal(blockSize=w,
// ksize=3) up to its constant normalisation: cornerMinEigenVal = score · 4 / (255 w)².
namespace sirvio {

// Score at the pixel nearest to `px` in an 8-bit grey image, over an odd window w. NaN when
// the window and its one-pixel gradient margin do not fit inside the image.
double minEigenScore(const cv::Mat& image, const Eigen::Vector2d& px, int window);

// The 2×2 matrix G itself (same conventions), for tests and diagnostics; false when the
// window does not fit.
bool spatialGradientMatrix(const cv::Mat& image, const Eigen::Vector2d& px, int window,
                           Eigen::Matrix2d* G);

}  // namespace sirvio
