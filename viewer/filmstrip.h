#pragma once
// Contact sheet of one approach: frames in a grid, each stamped with its label (time, outcome).

#include <cstddef>
#include <string>
#include <vector>

#include "physics/airframe.h"
#include "viewer/episode_file.h"
#include "viewer/episode_view.h"
#include "viewer/image.h"

namespace perch::viewer {

struct FilmstripParams {
  int columns = 4;                  ///< frames per row, ≥ 1
  int gap_px = 4;                   ///< border between and around frames, px, ≥ 0
  int label_scale = 2;              ///< bitmap-font scale of the labels (8 px × scale tall), ≥ 1
  Rgb background{32, 33, 38};       ///< colour of the borders
  Rgb label_colour{250, 250, 250};  ///< label text, on a translucent dark box
};

/// Lays the frames (all the same size) out row by row and draws labels[i] in frame i's top-left
/// corner. Throws std::invalid_argument for no frames, mismatched sizes or label count, or bad
/// params.
[[nodiscard]] Image make_filmstrip(const std::vector<Image>& frames, const std::vector<std::string>& labels,
                                   const FilmstripParams& params = {});

/// `count` step indices nearest to times spread evenly over the episode, first and last step included, with
/// the touchdown step (if any) replacing the nearest one; sorted, without duplicates (so fewer than
/// `count` for very short episodes). Throws std::invalid_argument for count < 1.
[[nodiscard]] std::vector<std::size_t> filmstrip_steps(const EpisodeRecord& episode, int count);

/// Renders the `count` frames of filmstrip_steps(episode, count) at `frame_params` size, labelled
/// by EpisodeView::label, and lays them out with make_filmstrip.
[[nodiscard]] Image render_filmstrip(const EpisodeRecord& episode, const physics::Airframe& airframe,
                                     const RendererParams& frame_params, const CameraOverride& camera, int count,
                                     const FilmstripParams& params = {});

}  // namespace perch::viewer
