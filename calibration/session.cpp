#include "calibration/session.h"

#include <cmath>

#include "render/effects.h"

namespace lippmann::calibration {

using vision::Vec3;

render::Scene marker_scene(const render::DisplayParams& display, Vec3 at_mm) {
  const int n = 64;
  auto img = std::make_shared<render::ImageRGBA8>(n, n);
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) {
      const double dx = c + 0.5 - n / 2.0, dy = r + 0.5 - n / 2.0, d = std::hypot(dx, dy);
      const bool ring = d > 24 && d < 31, cross = (std::abs(dx) < 3 || std::abs(dy) < 3) && d < 20;
      std::uint8_t* p = img->at(c, r);
      if (ring || cross) {
        p[0] = 255;
        p[1] = ring ? 60 : 255;
        p[2] = ring ? 40 : 255;
        p[3] = 255;
      }
    }
  render::Scene s;
  s.display = display;
  render::Layer l;
  l.name = "marker";
  l.image = img;
  l.width_mm = l.height_mm = 12;
  l.center_x_mm = at_mm.x;
  l.center_y_mm = at_mm.y;
  l.depth_mm = at_mm.z;
  l.interactive = true;
  s.layers.push_back(l);
  return s;
}

CalibrationSession::CalibrationSession(const ProcedureConfig& config, const render::DisplayParams& display,
                                       common::ParallelFor parallel, const vision::SkinParams& tracking_skin,
                                       std::int64_t now_ns)
    : procedure_(config, now_ns) {
  const render::Scene marker = marker_scene(display, procedure_.target_mm());
  marker_ = std::make_unique<render::CpuRenderer>(marker, render::effects_from_needs(render::needed_effects(marker)),
                                                  std::move(parallel));
  marker_->render();
  if (procedure_.sampling_skin()) sampler_ = std::make_unique<vision::SkinSampler>(tracking_skin, config.skin_fit);
  message_ = procedure_.sampling_skin() ? "calibrating: hold the fingertip on marker 1 (learning the hand's colour)"
                                        : "calibrating: marker 1 of " + std::to_string(procedure_.target_count());
}

std::optional<vision::SkinParams> CalibrationSession::renewed_skin() const {
  if (skin_fit_ && skin_fit_->status == vision::SkinFitStatus::ok) return skin_fit_->skin;
  return std::nullopt;
}

std::string CalibrationSession::skin_note() const {
  if (renewed_skin()) return ", skin model renewed";
  if (skin_fit_) return ", skin model kept (" + vision::to_string(skin_fit_->status) + ")";
  return "";
}

CalibrationSession::Event CalibrationSession::feed(const vision::StereoResult& r, const common::ImageView& left,
                                                   const common::ImageView& right, std::int64_t now_ns) {
  if (sampler_ && procedure_.sampling_skin()) {
    // The first hold: the hand around each tip found teaches the model
    // (about 20 us per view, only while the hold lasts).
    if (r.left_px) sampler_->add(left, *r.left_px);
    if (r.right_px) sampler_->add(right, *r.right_px);
  }
  Sighting seen{std::nullopt, r.left_px, r.right_px};
  if (r.status == vision::TrackStatus::ok && r.tip_mm) seen.tip_rig_mm = *r.tip_mm;

  const std::size_t before = procedure_.target_index();
  switch (procedure_.feed(seen, now_ns)) {
    case CalibrationProcedure::Step::timed_out:
      message_ = procedure_.sampling_skin()
                     ? "calibration refused: timed out while learning the hand's colour (no fingertip held still "
                       "on marker 1); the old calibration stays"
                     : "calibration refused: timed out after " + std::to_string(procedure_.target_index()) + " of " +
                           std::to_string(procedure_.target_count()) + " markers; the old calibration stays";
      return Event::refused;
    case CalibrationProcedure::Step::skin_sampled:
      skin_fit_ = sampler_->fit();
      sampler_.reset();
      message_ = std::string("calibrating: ") + (renewed_skin() ? "skin model renewed" : "skin model kept") +
                 "; marker 1 of " + std::to_string(procedure_.target_count());
      return Event::skin_fitted;
    case CalibrationProcedure::Step::finished:
      fit_ = procedure_.fit();
      if (fit_.status != FitStatus::ok) {
        message_ =
            "calibration refused (" + to_string(fit_.status) + "): " + fit_.message + "; the old calibration stays";
        return Event::refused;
      }
      message_ = "calibration " + fit_.message + skin_note();
      return Event::finished;
    case CalibrationProcedure::Step::running:
      break;
  }
  if (procedure_.target_index() == before) return Event::none;
  const Vec3 t = procedure_.target_mm();
  marker_->move_layer(0, t.x, t.y, t.z);
  message_ = "calibrating: marker " + std::to_string(procedure_.target_index() + 1) + " of " +
             std::to_string(procedure_.target_count());
  return Event::marker_moved;
}

}  // namespace lippmann::calibration
