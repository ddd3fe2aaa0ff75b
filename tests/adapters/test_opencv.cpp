#include <catch2/catch.hpp>
#include <lookaround/adapters/opencv.hpp>

using namespace lookaround;
using CvGeometry = Geometry<2, 3, 8, 8, 3>;

TEST_CASE("opencv: images and panoramas convert both ways, BGR <-> RGB", "[opencv]") {
  Image img(5, 4, 3);
  for (std::size_t i = 0; i < img.pixels.size(); ++i)
    img.pixels[i] = static_cast<std::uint8_t>(i * 11 % 256);
  img.set(1, 2, {200, 100, 50});  // R, G, B
  const cv::Mat m = image_to_mat(img);
  CHECK(m.rows == 4);
  CHECK(m.cols == 5);
  CHECK(m.type() == CV_8UC3);
  CHECK(m.at<cv::Vec3b>(2, 1) == cv::Vec3b(50, 100, 200));  // B, G, R
  CHECK(mat_to_image(m).pixels == img.pixels);

  // A region of interest (non-contiguous rows) and a gray Mat as panoramas.
  cv::Mat big(10, 10, CV_8UC3, cv::Scalar(1, 2, 3));
  big.at<cv::Vec3b>(3, 4) = cv::Vec3b(9, 8, 7);
  const Image roi = mat_to_panorama(big(cv::Rect(4, 3, 2, 2)));
  CHECK(roi.width == 2);
  CHECK(roi.at(0, 0, 0) == 7);
  CHECK(roi.at(1, 1, 0) == 3);
  const Image gray = mat_to_panorama(cv::Mat(3, 6, CV_8UC1, cv::Scalar(42)));
  CHECK(gray.channels == 3);
  CHECK(gray.at(5, 2, 2) == 42);
  CHECK(panorama_to_mat(gray).at<cv::Vec3b>(0, 0) == cv::Vec3b(42, 42, 42));

  CHECK_THROWS_WITH(mat_to_image(cv::Mat(2, 2, CV_32FC3)), Catch::Contains("8-bit"));
  CHECK_THROWS_WITH(mat_to_image(cv::Mat()), Catch::Contains("empty"));
}

TEST_CASE("opencv: one view of a viewgrid converts both ways", "[opencv]") {
  ViewgridBatch<CvGeometry, std::uint8_t> b(2);
  for (int c = 0; c < 3; ++c) b.channel(1, 1, 2, c).setConstant(static_cast<std::uint8_t>(10 + c));
  b(1, 1, 2, 0, 7, 0) = 255;  // red at the bottom-left pixel
  const cv::Mat m = view_to_mat(b, 1, 1, 2);
  CHECK(m.type() == CV_8UC3);
  CHECK(m.at<cv::Vec3b>(0, 0) == cv::Vec3b(12, 11, 10));
  CHECK(m.at<cv::Vec3b>(7, 0) == cv::Vec3b(12, 11, 255));

  ViewgridBatch<CvGeometry, std::uint8_t> c(2);
  mat_to_view(m, c, 0, 0, 1);
  CHECK((c.view(0, 0, 1) == b.view(1, 1, 2)).all());
  CHECK(c.view(0, 0, 0).maxCoeff() == 0);
  CHECK_THROWS_WITH(mat_to_view(cv::Mat(8, 9, CV_8UC3), c, 0, 0, 0),
                    Catch::Contains("expected a 8 x 8 cv::Mat of 3 channels, got 8 x 9 of 3"));
  CHECK_THROWS_WITH(mat_to_view(cv::Mat(8, 8, CV_8UC1), c, 0, 0, 0),
                    Catch::Contains("got 8 x 8 of 1"));
  CHECK_THROWS_AS(mat_to_view(m, c, 0, 2, 0), std::out_of_range);
}
