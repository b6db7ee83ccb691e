#include "viewer/filmstrip.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "viewer/canvas.h"

namespace perch::viewer {

Image make_filmstrip(const std::vector<Image>& frames, const std::vector<std::string>& labels,
                     const FilmstripParams& p) {
  if (frames.empty()) throw std::invalid_argument("filmstrip: no frames");
  if (labels.size() != frames.size()) {
    throw std::invalid_argument("filmstrip: " + std::to_string(labels.size()) + " labels for " +
                                std::to_string(frames.size()) + " frames");
  }
  if (p.columns < 1 || p.gap_px < 0 || p.label_scale < 1) {
    throw std::invalid_argument("filmstrip: need columns ≥ 1, gap_px ≥ 0, label_scale ≥ 1, got " +
                                std::to_string(p.columns) + ", " + std::to_string(p.gap_px) + ", " +
                                std::to_string(p.label_scale));
  }
  const int fw = frames.front().width, fh = frames.front().height;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    if (frames[i].width != fw || frames[i].height != fh) {
      throw std::invalid_argument("filmstrip: frame " + std::to_string(i) + " is " + std::to_string(frames[i].width) +
                                  "×" + std::to_string(frames[i].height) + ", frame 0 is " + std::to_string(fw) + "×" +
                                  std::to_string(fh));
    }
  }
  const int n = static_cast<int>(frames.size());
  const int cols = std::min(p.columns, n);
  const int rows = (n + cols - 1) / cols;
  Image sheet(cols * fw + (cols + 1) * p.gap_px, rows * fh + (rows + 1) * p.gap_px, p.background);
  const int pad = 2 * p.label_scale;
  for (int i = 0; i < n; ++i) {
    const int x0 = p.gap_px + (i % cols) * (fw + p.gap_px);
    const int y0 = p.gap_px + (i / cols) * (fh + p.gap_px);
    blit(frames[i], sheet, x0, y0);
    if (!labels[i].empty()) {
      fill_rect(sheet, x0, y0, text_width(labels[i], p.label_scale) + 2 * pad, text_height(p.label_scale) + 2 * pad,
                {0, 0, 0}, 0.55);
      draw_text(sheet, x0 + pad, y0 + pad, labels[i], p.label_colour, p.label_scale);
    }
  }
  return sheet;
}

std::vector<std::size_t> filmstrip_steps(const EpisodeRecord& e, int count) {
  if (count < 1) throw std::invalid_argument("filmstrip: frame count must be ≥ 1, got " + std::to_string(count));
  if (e.steps.empty()) return {};
  const double t0 = e.steps.front().time_s, t1 = e.steps.back().time_s;
  std::vector<std::size_t> out;
  for (int k = 0; k < count; ++k) {
    const double t = count == 1 ? t1 : t0 + (t1 - t0) * k / (count - 1);
    // Nearest recorded step to t (not the last one before it: step times carry rounding).
    std::size_t i = step_at_time(e, t);
    if (i + 1 < e.steps.size() && std::abs(e.steps[i + 1].time_s - t) < std::abs(e.steps[i].time_s - t)) ++i;
    out.push_back(i);
  }
  if (const auto td = touchdown_step(e)) {
    // Replace the frame nearest in time to touchdown, so the sheet always shows the contact.
    const double t_td = e.steps[*td].time_s;
    const auto nearest = std::min_element(out.begin(), out.end(), [&](std::size_t a, std::size_t b) {
      return std::abs(e.steps[a].time_s - t_td) < std::abs(e.steps[b].time_s - t_td);
    });
    *nearest = *td;
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

Image render_filmstrip(const EpisodeRecord& episode, const physics::Airframe& airframe,
                       const RendererParams& frame_params, const CameraOverride& camera, int count,
                       const FilmstripParams& params) {
  EpisodeView view(episode, airframe, frame_params, camera);
  std::vector<Image> frames;
  std::vector<std::string> labels;
  for (const std::size_t k : filmstrip_steps(episode, count)) {
    frames.push_back(view.render_step(k));
    labels.push_back(view.label(k));
  }
  return make_filmstrip(frames, labels, params);
}

}  // namespace perch::viewer
