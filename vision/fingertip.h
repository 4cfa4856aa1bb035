#pragma once
// Fingertip of a pointing hand in one camera image: skin mask, median filter,
// the largest components, centroid, contour extremities (up to five candidates
// per component with scores), the pointing one chosen, optional sub-pixel
// refinement of every candidate (or, deferred, of those asked for), and a
// region-of-interest search around the last tip with full-frame fallback.

#include <cstddef>
#include <optional>
#include <vector>

#include "vision/background.h"
#include "vision/blob.h"
#include "vision/geometry.h"
#include "vision/image.h"
#include "vision/skin.h"

namespace lippmann::vision {

/// What the sub-pixel tip finds the finger's colour edges on (docs/vision.md,
/// "Sub-pixel refinement").
enum class EdgeSignal {
  /// Cb and Cr: blind to the shading that darkens a finger toward its rim,
  /// the sharpest edge where the camera sends full-resolution colour.
  chroma,
  /// Luma where it differs between the two sides (else chroma): full
  /// resolution in every format, for an MJPEG camera, whose 4:2:0 chroma in
  /// 8 x 8 blocks blurs and shifts chroma edges by a pixel; shading moves
  /// the luma edge of a finger's darker side inward by up to a pixel.
  luma,
  /// Per view, from what the wire did to its colour (ImageView::chroma):
  /// luma for a frame that came through a lossy codec (MJPEG), chroma
  /// otherwise (docs/vision.md, "Through MJPEG and motion blur").
  automatic,
};

/// The edges refine_tip finds on in `image` when asked for `signal`: chroma
/// or luma as asked, and for automatic the one the view's chroma calls for.
EdgeSignal edge_signal_for(EdgeSignal signal, const ImageView& image);

struct FingertipParams {
  /// Contour points this close to the searched window's edge (image border or
  /// ROI edge) are cut points: never a fingertip, nor a peak beside one.
  int border_margin_px = 2;
  /// An extremity must stand out of the contour's distance profile by this
  /// fraction of sqrt(component area) to be a candidate (knuckle bumps do not).
  double min_prominence_frac = 0.12;
  int max_candidates = 5;  ///< per component
  /// Skin components searched, largest first: the hand need not be the
  /// largest skin region (a person walking behind it, a face on the wall);
  /// the stereo pairing decides which one holds the tip.
  int max_components = 3;
  bool subpixel = true;  ///< refine the chosen tip on the colour image (see docs/vision.md)
  /// With subpixel: chords across the finger whose colour edges centre the tip
  /// (3..16); 0 centres it on the cap's contour points (whole pixels, cheaper).
  int edge_chords = 6;
  EdgeSignal edge_signal = EdgeSignal::automatic;  ///< with subpixel: where the colour edges are found
  bool half_resolution = false;                    ///< segment at half resolution, refine at full
  bool use_roi = true;                             ///< search around the hint first
  int roi_half_px = 88;                            ///< ROI = hint +- this, clamped to the image
};

struct TipCandidate {
  Vec2 px;                 ///< image (col, row)
  double score = 0;        ///< distance from the reference point / the largest such distance (1 = chosen)
  double distance_px = 0;  ///< from the reference point (centroid, or arm entry when the hand is cut)
  double prominence_px = 0;
  std::size_t contour_index = 0;  ///< position on its component's traced contour
  int component = 0;              ///< which component (0 = the largest)
  /// Across the finger behind the tip (finger_width_px), image pixels, along
  /// the axis_apex fit or, for a contour too short for it, across the
  /// direction from the reference point; 0 when not measured.
  double width_px = 0;
  /// px is the sub-pixel tip (refine_tip); false: the apex's contour point,
  /// not refined (FingertipFinder::defer_subpixel, or subpixel off).
  bool refined = false;
};

enum class ViewStatus { found, no_hand, no_tip };

struct ViewResult {
  ViewStatus status = ViewStatus::no_hand;
  Vec2 tip;  ///< the chosen candidate (refined if asked)
  /// Per component (largest first) its candidates best first; the chosen
  /// one (the largest component's best) first of all.
  std::vector<TipCandidate> candidates;
  Vec2 centroid;                ///< of the largest component, image pixels
  Vec2 reference;               ///< point its extremities are measured from
  long long area_px = 0;        ///< of the largest component, at the working resolution
  bool touches_border = false;  ///< the largest component is cut by the window edge (arm)
  int components = 0;           ///< components searched
  bool used_roi = false;
  PixelRect searched;  ///< the window that produced the answer
};

/// Holds the scratch memory of one camera's detection; not shared between threads.
class FingertipFinder {
 public:
  /// Finds the tip in image. With params.use_roi and a hint, the window around
  /// the hint is searched first and the full frame only when that finds no tip
  /// within roi_half_px / 2 of the hint.
  /// `bounds` limits the full-frame search (the interaction volume's
  /// projection); with `background`, only its foreground can be the hand.
  ViewResult find(const ImageView& image, const SkinParams& skin, const FingertipParams& params,
                  std::optional<Vec2> hint = std::nullopt, std::optional<PixelRect> bounds = std::nullopt,
                  const BackgroundModel* background = nullptr);

  /// One window, no fallback (exposed for tests and benchmarks).
  ViewResult find_in(const ImageView& image, PixelRect window, const SkinParams& skin, const FingertipParams& params,
                     const BackgroundModel* background = nullptr);

  /// With params.subpixel, find refines only the chosen candidate (the
  /// first) and leaves the others at their apex's contour point until
  /// refine() is asked for them: the stereo pairing needs the sub-pixel tip
  /// of the pairs it tries, mostly the first, not of every extremity of
  /// every component. Off (the default): every candidate is refined.
  void defer_subpixel(bool on) { defer_ = on; }

  /// Refines candidate i of `res`, the answer of this finder's last find on
  /// `image` with the same skin and params (its contours are kept until the
  /// next find); nothing when it is refined already (or subpixel is off).
  void refine(const ImageView& image, const SkinParams& skin, const FingertipParams& params, ViewResult& res,
              std::size_t i) const;

 private:
  bool defer_ = false;
  std::vector<std::vector<Vec2>> contours_;  // per component searched, image pixels
  Mask raw_, filtered_;
  std::vector<std::uint16_t> median_scratch_;
  BlobWorkspace blobs_;
  std::vector<Blob> components_;
  std::vector<TipCandidate> local_;
  std::vector<double> dist_;
  std::vector<std::uint8_t> cut_;
};

/// Candidate extremities of a traced contour (exposed for tests): window is
/// the mask size, centroid from the moments.
void contour_candidates(const std::vector<Vec2>& contour, int window_w, int window_h, Vec2 centroid, long long area_px,
                        const FingertipParams& params, std::vector<TipCandidate>& out, Vec2& reference,
                        bool& touches_border, std::vector<double>& dist_scratch,
                        std::vector<std::uint8_t>& cut_scratch);

/// The apex of the finger around contour point index: the contour point
/// farthest along the finger's axis (not the point farthest from the centroid,
/// which sits on the side of the rounded tip). axis receives the unit direction.
std::size_t axis_apex(const std::vector<Vec2>& contour, std::size_t index, double step_px, Vec2* axis);

/// The width of the protrusion at contour point `apex` with axis `u`: the
/// lateral extent of the contour within depth h behind the apex, h = 4 px
/// first and then half the width found, until it settles (a finger's two
/// sides are parallel below its rounded cap, so its width stops growing; a
/// knuckle or a fist edge, rounded on a large radius, keeps widening).
double finger_width_px(const std::vector<Vec2>& contour, std::size_t apex, Vec2 u);

/// Sub-pixel tip: the apex, centred across the finger on the colour edges of
/// its sides along `edge_chords` chords behind it (or, with fewer than 3, or
/// when those fail, on the contour points of the cap), then moved along the
/// finger axis to where the colour crosses halfway from skin to background
/// (undoes the median filter's erosion). contour in image pixels, tip_index =
/// the tip's index on it; signal as edge_signal_for resolves it.
Vec2 refine_tip(const ImageView& image, const SkinParams& skin, const std::vector<Vec2>& contour, std::size_t tip_index,
                double contour_step_px, int edge_chords = 6, EdgeSignal signal = EdgeSignal::automatic);

}  // namespace lippmann::vision
