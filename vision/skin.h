#pragma once
// Skin segmentation in full-range YCbCr (Chai and Ngan's chroma box) and the
// binary median filter that cleans the mask.

#include "vision/image.h"

namespace lippmann::vision {

/// A pixel is skin when cb_min <= Cb <= cb_max and cr_min <= Cr <= cr_max.
/// Defaults: Chai and Ngan (1999), full-range YCbCr.
struct SkinParams {
  int cb_min = 77, cb_max = 127;
  int cr_min = 133, cr_max = 173;
  int median_px = 5;      ///< odd window size of the median filter; 1 = off
  int min_area_px = 300;  ///< smaller components are not a hand (full-resolution pixels)
};

/// Classifies the pixels of rect (inside the image) into mask (resized to the
/// rect, 1 = skin). BGR: chroma per pixel from integer BT.601 full-range
/// coefficients. YUYV: the camera's Cb/Cr are used as they are (no colour
/// conversion), each pair of pixels sharing its chroma. The two give the same
/// mask when the YUYV frame is bgr_to_yuyv() of a BGR frame whose horizontal
/// pixel pairs have one colour (4:2:2 has one chroma per pair; elsewhere they
/// differ only where the chroma changes inside a pair). For YUYV, rect.x0 and
/// rect.x1 must be even (odd values are widened to the pair).
void classify_skin(const ImageView& image, PixelRect rect, const SkinParams& params, Mask& mask);

/// Half resolution: mask pixel (i, j) classifies image pixel (x0 + 2i, y0 + 2j)
/// (for YUYV: the chroma of that pair). rect.x0 and rect.y0 must be even.
void classify_skin_half(const ImageView& image, PixelRect rect, const SkinParams& params, Mask& mask);

/// Binary median of odd window size (majority vote of window_px^2 pixels),
/// replicating the edge pixels as OpenCV's medianBlur does. window_px <= 1 copies.
/// scratch avoids allocations between calls.
void median_binary(const Mask& in, int window_px, Mask& out, std::vector<std::uint16_t>& scratch);

}  // namespace lippmann::vision
