#pragma once
// Multi-collision synthesis, as the study built its multi-collision set: take
// a base sequence, cut the moving object (its mask) out of the frames around
// another sequence's collision and paste it into the base frames so that the
// donor's collision falls at a random time T_patch, keeping the donor's
// frame-to-frame motion and its audio-video timing (its impact clip lands at
// T_patch + (donor A_impact start − donor video collision time), i.e. its
// flight delay and AV offset are kept). Where the donor's impact clip does not
// overlap an impact already in the audio it overwrites that audio segment;
// where it overlaps, it is added. Sequences get 2 or 3 collisions from
// different-looking donors (another object) or similar-looking ones (same
// object or same material), and audio-visual pairs are cut from them.
//
// Store fields (/multi/{train,test}/, written by the assembly; same layout as
// /pairs/{split}/, one row per MultiPair):
//   rgb             uint8 [P, C, C, 3]    MultiPair::rgb (RGB crop of the merged frame)
//   flow            float32 [P, C, C, 2]  MultiPair::flow (merged frame → previous merged frame)
//   mask            uint8 [P, C, C]       MultiPair::mask (only the pair's object; zeros if
//   invalid) audio           float32 [P, L]        MultiPair::audio label           uint8 [P]
//   MultiPair::label (1 valid) kind            int32 [P]             MultiPair::kind (PairKind: 0
//   valid, 1 quiet audio,
//                                         2 an impact clip whose object is not in the frame)
//   frame           int32 [P]             MultiPair::frame (index into the base sequence's frames)
//   sequence        int32 [P]             MultiPair::sequence (the base sequence, /index/sequences)
//   audio_sequence  int32 [P]             MultiPair::audio_sequence (sequence whose impact or
//                                         recording the audio comes from)
//   multi_sequence  int32 [P]             MultiPair::multi_sequence (row in the per-sequence
//                                         fields below)
//   impact          int32 [P]             MultiPair::impact (which impact of the multi-sequence the
//                                         audio holds; −1 for quiet audio and outside clips)
// and one row per MultiSequence (M rows, K = 3 columns, −1 / NaN where a
// sequence has only 2 collisions):
//   seq_base            int32 [M]        MultiSequence::base_sequence
//   seq_collisions      int32 [M]        MultiSequence::impacts.size() (2 or 3)
//   seq_similar         uint8 [M]        MultiSequence::similar
//   seq_impact_sequence int32 [M, K]     MultiImpact::sequence (impact 0 is the base)
//   seq_t_collision_s   float64 [M, K]   MultiImpact::t_video_collision_s (base timeline)
//   seq_t_onset_s       float64 [M, K]   MultiImpact::t_onset_s (base timeline)
//   seq_overlapped      uint8 [M, K]     MultiImpact::overlapped (audio added, not overwritten)
//   attrs: audio_rate_hz, pair_count_target
#include <cstdint>
#include <limits>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "fbd/dataset/names.h"
#include "fbd/dataset/pairs.h"
#include "fbd/vision/optical_flow.h"

namespace fbd::dataset {

// A light view of one stored sequence, filled by the assembly from a part file.
struct MultiSource {
  std::string id;               // sequence id (messages and provenance)
  int sequence_index = -1;      // index into /index/sequences; −1: its position in the sources
  Split split = Split::kTrain;  // only sequences of one split are combined
  std::string object, material;

  std::vector<double> t_video_s;   // frame times (clip timeline)
  std::vector<cv::Mat> crop;       // CV_8UC3 C×C crops (colour order: MultiOptions::input_is_bgr)
  std::vector<cv::Mat> crop_mask;  // CV_8UC1 0/1 object mask per crop
  // Video collision time; when not finite, the time of collision_frame.
  double t_collision_s = std::numeric_limits<double>::quiet_NaN();
  int collision_frame = -1;

  std::vector<float> audio;  // the window's audio from audio_t0_s
  int audio_rate_hz = 48000;
  double audio_t0_s = 0;
  std::vector<float> a_impact;   // the impact clip A_impact …
  double a_impact_t0_s = 0;      // … and the time of its first sample (clip timeline)
  std::vector<double> onsets_s;  // impact onsets in the window (clip timeline)
};

enum class DonorLook {
  kDifferent,  // donors show another object than the base and each other
  kSimilar,    // donors show the base's object or an object of the base's material
};

struct MultiOptions {
  uint64_t seed = 1;
  int pair_count = 0;          // pairs to make for the split (the study: ~¼ of the single pairs)
  int pairs_per_impact = 4;    // valid pairs per impact; as many invalid ones per sequence
  double three_share = 0.5;    // share of 3-collision sequences (the rest have 2)
  double similar_share = 0.5;  // share of sequences with similar-looking donors
  double patch_half_span_s = 0.1;  // donor frames within this of its collision are pasted
  double valid_half_span_s = 0.05;  // valid pairs: frames within this of the collision (≥ 3 frames)
  double min_collision_gap_s = 0;    // between video collisions of one sequence
  double max_shift_fraction = 0.35;  // donor's random shift inside the crop, share of C
  double quiet_min_gap_s = 0.05;     // quiet audio keeps this far from every onset
  bool input_is_bgr = false;         // crops are BGR (else RGB, as stored)
  bool keep_sequences = false;       // return the merged sequences' frames and masks too
};

struct MultiImpact {
  int source = -1;    // index into the sources
  int sequence = -1;  // its /index/sequences index
  std::string object, material;
  double shift_s = 0;                 // source time + shift_s = base time (0 for the base)
  cv::Point offset_px{0, 0};          // where the donor object was moved inside the crop
  double t_video_collision_s = 0;     // on the base timeline (T_patch for a donor)
  int collision_frame = 0;            // base frame nearest that time
  double t_onset_s = 0;               // impact onset on the base timeline
  double a_impact_t0_s = 0;           // its A_impact's start on the base timeline
  int64_t a_impact_first_sample = 0;  // index of that start in MultiSequence::audio
  bool overlapped = false;  // its clip overlapped an earlier impact: added, not overwritten
};

struct MultiSequence {
  int base_source = -1;
  int base_sequence = -1;
  Split split = Split::kTrain;
  bool similar = false;
  std::vector<MultiImpact> impacts;  // [0] is the base's own collision

  // Filled by compose_multi_sequence (dropped by synthesize_multi_pairs
  // unless keep_sequences): the merged frames on the base's timeline …
  std::vector<double> t_video_s;
  std::vector<cv::Mat> crop;  // same colour order as the input
  // … each impact's object pixels visible in each frame ([impact][frame], 0/1;
  // later pastes hide earlier objects) …
  std::vector<std::vector<cv::Mat>> object_mask;
  // … and the merged audio on the base's audio grid.
  std::vector<float> audio;
  int audio_rate_hz = 48000;
  double audio_t0_s = 0;
};

struct MultiPair : Pair {
  cv::Mat rgb;              // CV_8UC3 RGB composed crop (no sequence holds it)
  int multi_sequence = -1;  // index into MultiPairSet::sequences
  int impact = -1;          // impact whose clip is the audio; −1 when none of them
  int sequence = -1;        // base sequence (/index/sequences)
  int audio_sequence = -1;  // sequence the audio comes from
};

struct MultiPairSet {
  Split split = Split::kTrain;
  std::vector<MultiSequence> sequences;
  std::vector<MultiPair> pairs;
};

// Pastes `donors` (indices into sources) into `base`: donor d's collision
// frame goes to base frame patch_frames[d] and its object is moved by
// offsets[d] pixels inside the crop. The caller keeps the audio in range
// (synthesize_multi_pairs only draws placements that fit). Throws fbd::Error
// (input) naming the sequence for mismatched crop sizes or audio rates, empty
// frames or a missing collision time.
MultiSequence compose_multi_sequence(const std::vector<MultiSource>& sources, int base,
                                     const std::vector<int>& donors,
                                     const std::vector<int>& patch_frames,
                                     const std::vector<cv::Point>& offsets,
                                     const MultiOptions& options);

// Sources that may join `base` as donors: same split, another sequence, and
// for kDifferent another object than the base and every `already` donor, for
// kSimilar the base's object or material.
std::vector<int> donor_candidates(const std::vector<MultiSource>& sources, int base,
                                  const std::vector<int>& already, DonorLook look);

// Valid and invalid pairs of one merged sequence (see the store fields above).
std::vector<MultiPair> make_multi_pairs(const std::vector<MultiSource>& sources,
                                        const MultiSequence& sequence, int multi_index,
                                        const MultiOptions& options, vision::OpticalFlow& flow,
                                        uint64_t seed);

// Builds merged sequences of `split` from the sources of that split only,
// until options.pair_count pairs are made (exactly that many, fewer when the
// split has no room: too few sequences, or none that fit). Deterministic for
// options.seed and the sources' order.
MultiPairSet synthesize_multi_pairs(const std::vector<MultiSource>& sources, Split split,
                                    const MultiOptions& options, vision::OpticalFlow& flow);

}  // namespace fbd::dataset
