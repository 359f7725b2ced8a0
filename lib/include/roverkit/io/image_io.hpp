#pragma once
/// @file Images: PNG (8 or 16 bit) through OpenCV, disparity maps as PFM (Middlebury's float
/// format: rows stored bottom-up, negative scale = little-endian, +inf = invalid).

#include <opencv2/core.hpp>
#include <istream>
#include <ostream>
#include <string>

namespace roverkit::io {

/// Reads an image as stored (grey or colour, 8 or 16 bit); `-` reads standard input. Throws
/// InputError when missing, unreadable or empty.
cv::Mat read_image(const std::string& path);
/// read_image for a PNG only: another format (a PFM, a PPM) is an InputError.
cv::Mat read_png(const std::string& path);
/// Writes a PNG atomically (8- or 16-bit, 1/3/4 channels).
void write_png(const cv::Mat& image, const std::string& path);

/// Reads a PFM ("Pf" grey or "PF" colour; returns CV_32FC1 or CV_32FC3, top row first).
cv::Mat read_pfm(std::istream& in, const std::string& file);
cv::Mat read_pfm(const std::string& path);
/// Writes a CV_32FC1 image as little-endian grey PFM (bottom-up rows).
void write_pfm(const cv::Mat& image, std::ostream& out);
void write_pfm(const cv::Mat& image, const std::string& path);

}  // namespace roverkit::io
