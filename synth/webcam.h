#pragma once
// A cheap USB webcam, as a camera model: what such a camera does to the image
// the scene gives it, per camera, seeded and reproducible, stateless (frame f
// of camera c depends on (seed, c, f) only, so any frame can be rendered
// alone). Applied by synth::render_stereo when SynthEffects::webcam is set;
// `lippmann synth --camera webcam` and `simulation.camera = "webcam"` use it.
// The effects, in the order a camera meets them (docs/vision.md, "The webcam
// model", gives the ranges and why):
//  - motion blur of what moves (the hand, a person), not of the wall: the
//    frame is the wall plus the blurred difference to it, centred on the
//    frame's instant (the tip at mid-exposure);
//  - vignetting: the lens darkens toward the corners (1 - v r^2 in linear light);
//  - mains flicker: the light ripples at twice the mains frequency; the
//    exposure integrates it, a rolling shutter reads the rows at different
//    instants: horizontal bands that drift from frame to frame (beats);
//  - auto-exposure: a gain that wanders smoothly (a few slow waves) or is
//    drawn anew every frame (`jumping`), and that answers the scene's mean
//    brightness (a hand coming in darkens the room);
//  - auto white balance: the red and blue gains wander the same way and
//    answer the scene's colour (grey world: a hand filling half the image
//    shifts the wall's colour);
//  - the wire: YUYV 4:2:2 (the consumer converts: StereoFrame::yuyv) or MJPEG
//    (the JPEG is encoded and decoded here, 4:2:0, quality per camera).
// Gains act in linear light (sRGB decoded, multiplied, encoded again), as a
// sensor's do; a camera whose exposure, white balance or power-line
// frequency is locked (the daemon's controls) drops that effect.

#include <array>
#include <cstdint>
#include <optional>
#include <string>

#include "common/image.h"

namespace lippmann::synth {

enum class WebcamExposure {
  locked,   ///< a fixed exposure and gain (the controls locked it)
  smooth,   ///< auto-exposure wandering smoothly, answering the scene
  jumping,  ///< the gain drawn anew every frame (a broken or hunting AE)
};

enum class WebcamWire { bgr, yuyv, mjpeg, either };

struct WebcamModel {
  std::uint32_t seed = 1;  ///< per rig; each camera draws its own parameters from (seed, camera)
  double fps = 30;         ///< frame f is at t = f / fps (flicker, the AE's waves)
  WebcamExposure exposure = WebcamExposure::smooth;
  double locked_gain = 1;        ///< locked: the gain the exposure stays at (a control set it)
  double exposure_sigma = 0.06;  ///< smooth: the gain's typical excursion (log scale, standard deviation)
  /// smooth: the waves' periods are drawn from [p, 4 p]: p = 0.7 s gives a
  /// few % a frame at 30 fps.
  double exposure_period_s = 0.7;
  double exposure_response = 0.5;  ///< how much of the scene's brightness change the AE undoes (0..1)
  double jump = 0.25;              ///< jumping: the gain from [1 - jump, 1 + jump]
  bool white_balance_locked = false;
  double white_balance_sigma = 0.04;    ///< the red and blue gains' typical excursion
  double white_balance_response = 0.3;  ///< grey world: how much of the scene's colour cast it undoes
  /// The light's ripple: 100 (50 Hz mains) or 120 (60 Hz); 0: no flicker.
  double flicker_hz = 100;
  double flicker_amplitude = 0.2;  ///< the light's ripple (peak / mean - 1): fluorescent 0.1..0.3
  /// The exposure time the AE picked is drawn per camera from this range
  /// (ms); at a multiple of 1 / flicker_hz the ripple integrates to nothing.
  std::array<double, 2> exposure_ms{4, 16};
  bool power_line_locked = false;        ///< the camera's power-line control set: exposure a multiple of 1 / flicker_hz
  double readout_ms = 25;                ///< rolling shutter: first row to last
  double vignetting = 0.25;              ///< darkening at the corners (linear light)
  std::array<double, 2> blur_px{2, 8};   ///< motion blur of what moves, per frame drawn from this range; {0, 0}: none
  WebcamWire wire = WebcamWire::either;  ///< either: each camera draws YUYV or MJPEG
  std::array<int, 2> mjpeg_quality{55, 85};  ///< per camera drawn from this range
};

/// "clean" (none), "webcam" (the defaults: smooth AE), "webcam-jumping" (a
/// gain that jumps), "webcam-mjpeg" (MJPEG at quality 55 alone, nothing
/// else); none for another name.
std::optional<std::optional<WebcamModel>> parse_camera_model(const std::string& name);
/// The names parse_camera_model knows, for help texts and errors.
const char* camera_model_names();

/// What one camera of the model does at one frame (drawn from the model).
struct WebcamFrame {
  double gain = 1;                    ///< the AE's gain before it answers the scene
  std::array<double, 3> wb{1, 1, 1};  ///< B, G, R gains before grey world
  double exposure_ms = 10;
  double flicker_phase = 0;  ///< radians at t = 0
  double blur_px = 0;
  WebcamWire wire = WebcamWire::bgr;
  int quality = 85;
};
WebcamFrame webcam_frame(const WebcamModel& model, int camera, std::int64_t frame);

/// Applies the photometric effects and the wire to `image` (BGR) in place
/// (the motion blur is render_stereo's: it needs the wall). Returns the wire
/// the frame is sent in: for yuyv the caller converts (vision::bgr_to_yuyv).
WebcamWire apply_webcam(const WebcamModel& model, int camera, std::int64_t frame, common::BgrImage& image);

}  // namespace lippmann::synth
