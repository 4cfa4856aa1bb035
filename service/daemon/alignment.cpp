#include "service/daemon/alignment.h"

#include <system_error>

#include "common/format.h"
#include "formats/registration_file.h"
#include "render/alignment_pattern.h"
#include "service/daemon/log.h"

namespace lippmann::daemon {

namespace fs = std::filesystem;
using common::format_number;
using nlohmann::json;

void Alignment::load(const fs::path& file) {
  file_ = file;
  saved_.reset();
  active_.reset();
  source_ = "none";
  load_error_.clear();
  std::error_code ec;
  if (!fs::exists(file, ec)) {
    log_info(file.string() + ": no display registration saved; the scenes' displays as they are (lippmann ctl align)");
    return;
  }
  try {
    saved_ = formats::read_registration(file);
    active_ = saved_;
    source_ = file.string();
    log_info("display registration loaded from " + file.string());
  } catch (const std::exception& e) {
    load_error_ = e.what();
    log_error(load_error_ + "; running without the display registration (the scenes' displays as they are)");
  }
}

void Alignment::redraw(const render::DisplayParams& nominal, bool vd) {
  const render::DisplayParams d = active_ ? render::registered(nominal, *active_) : nominal;
  try {
    frame_ = render::alignment_pattern(d, vd);
  } catch (const std::exception& e) {  // out of memory; the values were checked
    log_error(std::string("alignment pattern: ") + e.what());
    frame_ = render::ImageRGBA8(nominal.panel_w_px, nominal.panel_h_px);
  }
}

Alignment::Outcome Alignment::set_mode(bool on, const render::DisplayParams& nominal, bool vd) {
  on_ = on;
  if (on) {
    redraw(nominal, vd);
    return {true, "align mode on: the panel shows the alignment pattern (docs/alignment.md)", false};
  }
  frame_ = {};
  return {true,
          std::string("align mode off: back to the scene") + (unsaved() ? " (registration unsaved: align save)" : ""),
          false};
}

Alignment::Outcome Alignment::handle(const AlignRequest& r, const render::DisplayParams& nominal, bool vd) {
  using A = AlignRequest::Action;
  using Q = AlignRequest::Quantity;
  Outcome out;
  switch (r.action) {
    case A::toggle:
      out = set_mode(!on_, nominal, vd);
      break;
    case A::on:
      out = set_mode(true, nominal, vd);
      break;
    case A::off:
      out = set_mode(false, nominal, vd);
      break;
    case A::save: {
      const render::Registration reg = active_.value_or(render::registration_of(nominal));
      try {
        formats::save_registration(file_, reg);
        saved_ = reg;
        active_ = reg;
        source_ = file_.string();
        load_error_.clear();
        out = {true, "registration saved to " + file_.string(), false};
      } catch (const std::exception& e) {
        out = {false, std::string("registration NOT saved (still in effect until restart): ") + e.what(), false};
      }
      break;
    }
    case A::reset: {
      const bool changed = active_ != saved_;
      active_ = saved_;
      source_ = saved_ ? file_.string() : "none";
      if (on_) redraw(nominal, vd);
      out = {true,
             saved_ ? "registration reset to " + file_.string()
                    : std::string("registration reset: none saved, the scenes' displays as they are"),
             changed};
      break;
    }
    case A::adjust: {
      if (!on_) {
        out = {false, "align mode is off: `align on` first (the adjustments are made on the pattern)", false};
        break;
      }
      render::Registration next = active_.value_or(render::registration_of(nominal));
      const std::array<double, 2> pitch = render::lens_pitch_px_of(render::registered(nominal, next));
      auto set = [&](double& field, double from) { field = r.absolute ? r.value : from + r.value; };
      std::array<double, 2> p = pitch;
      switch (r.quantity) {
        case Q::rotation:
          set(next.rotation_deg, next.rotation_deg);
          break;
        case Q::pitch_x:
          set(p[0], pitch[0]);
          next.lens_pitch_px = p;
          break;
        case Q::pitch_y:
          set(p[1], pitch[1]);
          next.lens_pitch_px = p;
          break;
        case Q::pitch:
          set(p[0], pitch[0]);
          set(p[1], pitch[1]);
          next.lens_pitch_px = p;
          break;
        case Q::offset_x:
          set(next.offset_x_mm, next.offset_x_mm);
          break;
        case Q::offset_y:
          set(next.offset_y_mm, next.offset_y_mm);
          break;
      }
      if (const auto issues = render::validate_registration(next, nominal, ""); !issues.empty()) {
        out = {false,
               std::string("align ")
                   .append(to_string(r.quantity))
                   .append(" refused, nothing changed: ")
                   .append(render::to_string(issues.front())),
               false};
        break;
      }
      active_ = next;
      redraw(nominal, vd);
      std::string now;
      switch (r.quantity) {
        case Q::rotation:
          now = "rotation_deg = " + format_number(next.rotation_deg, 12);
          break;
        case Q::pitch_x:
        case Q::pitch_y:
        case Q::pitch:
          now = "lens_pitch_px = [" + format_number(p[0], 12) + ", " + format_number(p[1], 12) + "]";
          break;
        case Q::offset_x:
        case Q::offset_y:
          now = "panel_offset_mm = [" + format_number(next.offset_x_mm, 12) + ", " +
                format_number(next.offset_y_mm, 12) + "]";
          break;
      }
      out = {true, now + " (unsaved: align save)", true};
      break;
    }
  }
  message_ = out.message;
  if (out.ok)
    log_info("align: " + out.message);
  else
    log_warning("align: " + out.message);
  return out;
}

json Alignment::report(const render::DisplayParams& nominal) const {
  const render::Registration r = active_.value_or(render::registration_of(nominal));
  json pitch = nullptr;
  if (r.lens_pitch_px) pitch = {(*r.lens_pitch_px)[0], (*r.lens_pitch_px)[1]};
  return {{"rotation_deg", r.rotation_deg},
          {"lens_pitch_px", pitch},
          {"lens_pitch_px_in_effect",
           [&] {
             const auto p = render::lens_pitch_px_of(render::registered(nominal, r));
             return json{p[0], p[1]};
           }()},
          {"panel_offset_mm", {r.offset_x_mm, r.offset_y_mm}},
          {"source", active_ ? source_ : std::string("none")},
          {"file", file_.string()},
          {"saved", !unsaved()},
          {"state", unsaved() ? "unsaved" : "saved"},
          {"align", on_ ? "on" : "off"},
          {"load_error", load_error_.empty() ? json(nullptr) : json(load_error_)},
          {"message", message_}};
}

}  // namespace lippmann::daemon
