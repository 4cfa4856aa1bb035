#pragma once
// The alignment pattern (docs/alignment.md): one lit pixel under each lens
// centre, as the display model places the lens grid on the panel, everything
// else black. Seen through a sheet registered as the model says, every lens
// looks equally lit (each shows its one pixel from straight ahead); a
// registration error makes the lit pixel drift across the lenses, which shows
// as moire bands of period p / |error| (rotation error delta in rad: period
// p / delta; relative pitch error eps: period p / eps).

#include "render/display.h"
#include "render/image.h"

namespace lippmann::render {

/// The panel pixel (col, row) containing a panel point (x, y) in mm, as
/// pixel_center_x_mm / _y_mm place the pixels: the pixel whose centre is
/// nearest. A point exactly on a pixel boundary belongs to the pixel to its
/// right (x) or below it (y), as lens cells are half-open (display.h). May
/// lie outside the panel.
struct PanelPixel {
  long long col = 0, row = 0;
};
PanelPixel pixel_at(const DisplayParams& d, double x_mm, double y_mm);

/// The pattern: W x H opaque black, and for each lens the pixel containing
/// its cell centre set to opaque white, when that pixel is on the panel and
/// its own centre lies in that lens's cell (so a lit pixel is always a pixel
/// of the array, and no two lenses share one; with a lens pitch of at least
/// sqrt(2) pixels the second condition always holds). `d` must pass validate().
ImageRGBA8 alignment_pattern(const DisplayParams& d, bool use_viewer_distance);

}  // namespace lippmann::render
