#pragma once
// What the display can show: viewing angle, sampling, mode, the depth range
// shown sharply and the spot size of an integrated point. Derivations in
// docs/optics.md.

#include <optional>

#include "render/display.h"

namespace lippmann::render {

/// Width of the light bundle that one panel pixel sends through its lens, at
/// depth z (geometric optics, thin lens of aperture p):
///   s(z) = p |1 - z / d| + pp |z| / g,   1/d = (g - f) / (f g)   (1/d = 0 in DPII).
double spot_size_mm(const DisplayParams& d, double depth_mm);

/// A depth is shown sharply while s(z) <= 2 p: the blur the optics add to the
/// lens-pitch sampling limit p is at most p itself. In DPII this is
/// |z| <= g p / pp, i.e. g times the pixels per lens.
inline constexpr double kSharpSpotInLensPitches = 2.0;

struct OpticsReport {
  double viewing_angle_deg = 0;
  double pixels_per_lens = 0;
  double elemental_pitch_mm = 0;
  IntegralMode mode = IntegralMode::DPII;
  std::optional<double> central_depth_mm;  // RPII only
  double spot_limit_mm = 0;                // 2 p
  bool has_sharp_range = false;            // false if no depth meets the criterion
  double sharp_min_mm = 0, sharp_max_mm = 0;
};

OpticsReport optics_report(const DisplayParams& d, bool use_viewer_distance);

/// Period, in mm on the array, of the moire a registration error produces
/// (docs/registration.md): the lens grid as the renderer assumes it (pitch p)
/// against the grid as it sits (pitch p (1 + e), turned by an extra angle
/// delta) beats with the period of two line gratings,
///   L = p (1 + e) / sqrt(1 + (1 + e)^2 - 2 (1 + e) cos delta),
/// i.e. p / |delta| for a rotation alone and p / |e| for a pitch alone.
/// nullopt when there is no error (no fringe at all) or the inputs are not
/// finite; the period grows without bound as the error goes to 0.
std::optional<double> fringe_period_mm(double lens_pitch_mm, double rotation_error_deg, double pitch_error_rel);

/// What the sheet's registration is and what an error in it would do.
struct RegistrationReport {
  double rotation_deg = 0;
  double pitch_px_x = 0, pitch_px_y = 0;  // as used (measured or nominal)
  double nominal_pitch_px = 0;            // lens_pitch_mm / pixel_pitch_mm
  bool pitch_measured = false;
  double offset_x_mm = 0, offset_y_mm = 0;
  /// How far 0.1 degree moves the lens grid's corner (in panel pixels and
  /// in lens pitches), and the fringe period of a 0.1 degree and a 0.1 %
  /// pitch error.
  double corner_shift_px_per_0p1deg = 0, corner_shift_lenses_per_0p1deg = 0;
  double fringe_mm_per_0p1deg = 0, fringe_mm_per_0p1pct = 0;
};
RegistrationReport registration_report(const DisplayParams& d);

}  // namespace lippmann::render
