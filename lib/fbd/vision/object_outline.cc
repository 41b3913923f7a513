#include "fbd/vision/object_outline.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "fbd/core/log.h"
#include "fbd/vision/mask_ops.h"
#include "fbd/vision/object_track.h"
#include "fbd/vision/untouched_zeros.h"

namespace fbd::vision {

namespace {

// The reference: of the frames within three of the key, the one whose mask
// holds the most pixels (the body's image least hidden by its own place in
// the background); any frame when none of those has a mask.
int reference_frame(const std::vector<cv::Mat>& masks, const std::vector<cv::Rect>& boxes,
                    size_t key) {
  int best = -1, best_count = 0;
  auto consider = [&](size_t k) {
    if (masks[k].empty() || boxes[k].empty()) return;
    const int count = cv::countNonZero(masks[k](boxes[k]));
    if (count > best_count) best = static_cast<int>(k), best_count = count;
  };
  const size_t n = masks.size();
  for (size_t k = key >= 3 ? key - 3 : 0; k < std::min(n, key + 4); ++k) consider(k);
  if (best < 0)
    for (size_t k = 0; k < n; ++k) consider(k);
  return best;
}

// How GrabCut starts: the difference mask as "probably object" and the rest
// of the context as "probably background", or (for the sliver of a body
// that barely moves, too little for a colour model) the whole context as
// "probably object".
enum class CutStart { kFromMask, kFromContext };

// The object's outline in `frame` around the difference mask `seed` (frame
// coordinates, its box `box`), in coordinates of `*context`; empty when the
// cut is not to be trusted.
cv::Mat cut_outline(const cv::Mat& frame, const cv::Mat& seed, const cv::Rect& box, CutStart start,
                    const OutlineOptions& o, cv::Rect* context) {
  const cv::Size size = frame.size();
  const int side = std::max(box.width, box.height);
  const int grow = std::max(o.min_context_px, static_cast<int>(std::ceil(o.context_ratio * side)));
  const cv::Rect inner = grown(box, 0.0, grow, size);
  const cv::Rect crop = grown(inner, 0.0, o.background_px, size);
  if (crop == inner) return {};  // no background band to learn from
  cv::Mat gc(crop.size(), CV_8UC1, cv::Scalar(cv::GC_BGD));
  const cv::Mat seed_crop = seed(crop);
  if (start == CutStart::kFromMask) {
    gc(inner - crop.tl()).setTo(cv::GC_PR_BGD);
    gc.setTo(cv::GC_PR_FGD, seed_crop);
  } else {
    gc(inner - crop.tl()).setTo(cv::GC_PR_FGD);
  }
  cv::Mat bgd, fgd;
  // GrabCut seeds its colour clusters from OpenCV's thread-local generator:
  // a fixed state makes the cut the same in every run and on every thread,
  // and the caller's state is put back.
  cv::RNG& rng = cv::theRNG();
  const uint64 saved = rng.state;
  rng.state = 0x5eed0f0b7ec7ULL;
  try {
    cv::grabCut(frame(crop), gc, cv::Rect(), bgd, fgd, o.iterations, cv::GC_INIT_WITH_MASK);
  } catch (const cv::Exception& e) {
    rng.state = saved;
    log::debug("object outline: grabCut failed: ", e.what());
    return {};
  }
  rng.state = saved;
  const cv::Mat object = (gc == cv::GC_FGD) | (gc == cv::GC_PR_FGD);
  cv::Mat labels;
  const int count = cv::connectedComponents(object, labels, 8, CV_32S);
  // The part that holds most of the seed.
  std::vector<int> overlap(count, 0);
  for (int y = 0; y < labels.rows; ++y)
    for (int x = 0; x < labels.cols; ++x)
      if (seed_crop.at<uint8_t>(y, x)) ++overlap[labels.at<int>(y, x)];
  int best = 0;
  for (int l = 1; l < count; ++l)
    if (overlap[l] > overlap[best] || best == 0) best = l;
  const int seed_pixels = cv::countNonZero(seed_crop);
  const double min_cover = start == CutStart::kFromMask ? o.min_cover : o.min_cover_from_context;
  if (best == 0 || seed_pixels == 0 || overlap[best] < min_cover * seed_pixels) return {};
  cv::Mat outline = labels == best;
  fill_holes(outline);
  // A cut that reaches the context's sides ran into the background (a ground
  // of the object's colours), unless that side is the frame's edge.
  const cv::Rect ob = cv::boundingRect(outline) + crop.tl();
  const bool left = ob.x <= inner.x && inner.x > 0;
  const bool top = ob.y <= inner.y && inner.y > 0;
  const bool right = ob.br().x >= inner.br().x && inner.br().x < size.width;
  const bool bottom = ob.br().y >= inner.br().y && inner.br().y < size.height;
  if (left || top || right || bottom) return {};
  *context = crop;
  return outline;
}

}  // namespace

OutlineResult outline_object(const std::vector<cv::Mat>& frames, size_t key,
                             std::vector<cv::Mat>& masks, std::vector<cv::Rect>& boxes,
                             const OutlineOptions& o) {
  OutlineResult result;
  const int n = static_cast<int>(frames.size());
  if (!o.enabled || n == 0 || masks.size() != frames.size() || boxes.size() != frames.size())
    return result;
  const int ref = reference_frame(masks, boxes, std::min(key, frames.size() - 1));
  if (ref < 0 || frames[ref].type() != CV_8UC3) return result;
  cv::Rect crop;
  cv::Mat outline = cut_outline(frames[ref], masks[ref], boxes[ref], CutStart::kFromMask, o, &crop);
  if (outline.empty())
    outline = cut_outline(frames[ref], masks[ref], boxes[ref], CutStart::kFromContext, o, &crop);
  if (outline.empty()) return result;
  result.outlined = true;
  result.reference = ref;

  // The template: the outline's box and a margin (its edge's gradient),
  // weighted by the outline grown by a pixel.
  const cv::Size size = frames[ref].size();
  const cv::Rect obox = cv::boundingRect(outline) + crop.tl();
  const cv::Rect tbox = grown(obox, 0.0, 2, size);
  cv::Mat shape = cv::Mat::zeros(tbox.size(), CV_8UC1);
  const cv::Rect common = crop & tbox;
  outline(common - crop.tl()).copyTo(shape(common - tbox.tl()));
  cv::Mat weight;
  cv::dilate(shape, weight, cv::Mat());
  const cv::Mat templ = frames[ref](tbox).clone();
  cv::Point2d ref_centroid;
  const bool have_centroid = mask_centroid(masks[ref], boxes[ref], &ref_centroid);

  std::vector<cv::Point> shift(n, cv::Point(0, 0));
  std::vector<bool> matched(n, false);
  matched[ref] = true;
  // The template moves on to the last frame matched once the match weakens
  // (a spinning body's texture turns, its shading changes); the outline's
  // shape goes with it unchanged.
  auto image_at = [&](int k, const cv::Point& s) -> cv::Mat {
    const cv::Rect at = tbox + s;
    if ((at & cv::Rect({0, 0}, size)) != at) return {};
    return frames[k](at);
  };
  for (int dir : {+1, -1}) {
    cv::Point last_shift(0, 0);
    cv::Point2d step(0, 0);  // per frame, from the last two matches
    int last = ref;
    cv::Mat current = templ;
    int current_frame = ref;
    for (int k = ref + dir; k >= 0 && k < n; k += dir) {
      if (frames[k].size() != size || frames[k].type() != CV_8UC3) break;
      const int gap = std::abs(k - last);
      std::vector<cv::Point> guesses{last_shift +
                                     cv::Point(static_cast<int>(std::lround(step.x * gap)),
                                               static_cast<int>(std::lround(step.y * gap)))};
      cv::Point2d c;
      if (have_centroid && !boxes[k].empty() && mask_centroid(masks[k], boxes[k], &c))
        guesses.emplace_back(static_cast<int>(std::lround(c.x - ref_centroid.x)),
                             static_cast<int>(std::lround(c.y - ref_centroid.y)));
      cv::Rect search;
      for (const cv::Point& g : guesses) search |= tbox + g;
      search = grown(search, 0.0, o.search_px, size);
      if (search.width < tbox.width || search.height < tbox.height) continue;
      auto best_match = [&](const cv::Mat& t, cv::Point* at) {
        cv::Mat score;
        cv::matchTemplate(frames[k](search), t, score, cv::TM_CCOEFF_NORMED, weight);
        cv::patchNaNs(score, -1.0);
        double best = 0;
        cv::minMaxLoc(score, nullptr, &best, nullptr, at);
        return best;
      };
      cv::Point at;
      double best = best_match(current, &at);
      if (best < o.reanchor_match && current_frame != last) {
        const cv::Mat moved = image_at(last, last_shift);
        if (!moved.empty()) {
          current = moved.clone();
          current_frame = last;
          best = best_match(current, &at);
        }
      }
      if (!(best >= o.min_match)) continue;
      const cv::Point s = search.tl() + at - tbox.tl();
      step = cv::Point2d(s - last_shift) / static_cast<double>(gap);
      last_shift = s;
      last = k;
      shift[k] = s;
      matched[k] = true;
    }
  }

  for (int k = 0; k < n; ++k) {
    if (!matched[k]) continue;
    const cv::Rect placed = (tbox + shift[k]) & cv::Rect({0, 0}, size);
    if (placed.empty()) continue;
    cv::Mat mask = untouched_zeros(size, CV_8UC1);
    shape(placed - tbox.tl() - shift[k]).copyTo(mask(placed));
    const cv::Rect b = cv::boundingRect(mask(placed));
    if (b.empty()) continue;
    masks[k] = mask;
    boxes[k] = b + placed.tl();
    ++result.matched;
  }
  return result;
}

}  // namespace fbd::vision
