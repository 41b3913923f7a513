#pragma once
// The whole object where the difference masks hold only part of it.
// A body that moves less than its own size over the window (a far ball at a
// high rate, a block that stops dead, a ball held and then let go) lies in
// the per-pixel median background wherever it stays longest, so the masks of
// segment_moving_region are its leading and trailing edges, or nothing
// while it rests. Its image is in every frame all the same. So in one frame
// where the masks hold it, its outline is cut from the colours inside and
// around its box (GrabCut, started from the difference mask as "probably
// object"), and that outline is found again in every frame of the window by
// masked template matching; where it matches well, it is the frame's mask.
// Where it does not (the body turns, blurs or is hidden), the frame keeps
// the mask it had.
#include <opencv2/core.hpp>
#include <vector>

namespace fbd::vision {

struct OutlineOptions {
  bool enabled = true;
  // The reference frame's mask box grown by this share of its size (and at
  // least min_context_px) may hold the object; a band of background_px
  // around that is the colour model's background.
  double context_ratio = 0.75;
  int min_context_px = 4;
  int background_px = 6;
  int iterations = 3;
  // GrabCut starts from the difference mask as "probably object". Where that
  // finds no outline (the sliver of a body that barely moves is too little
  // for a colour model), it starts again from the whole context as
  // "probably object". The outline must hold this share of the difference
  // mask (the second, of a sliver that is partly a ghost of the background)
  // and stay clear of the context box's sides (else it leaked into the
  // background).
  double min_cover = 0.5;
  double min_cover_from_context = 0.35;
  // A frame takes the outline where the masked correlation (colour, mean
  // removed) reaches this, searched this far around the predicted place.
  double min_match = 0.8;
  int search_px = 3;
  // Below this the template moves on to the last frame matched.
  double reanchor_match = 0.9;
};

struct OutlineResult {
  bool outlined = false;  // a valid outline was cut
  int reference = -1;     // the frame it was cut in
  int matched = 0;        // frames whose mask is now the outline
};

// `frames`: the window's BGR frames; `masks` and `boxes`: their object masks
// (CV_8UC1, empty where none) and boxes at the same resolution, replaced in
// place where the outline matches. `key`: the frame nearest the collision.
OutlineResult outline_object(const std::vector<cv::Mat>& frames, size_t key,
                             std::vector<cv::Mat>& masks, std::vector<cv::Rect>& boxes,
                             const OutlineOptions& options = {});

}  // namespace fbd::vision
