#pragma once
// The study's audio-visual correspondence experiment: MAVNet's pairing
// precision and recall on the store's test pairs, by pair set (single
// collisions from /pairs/test; the synthesized multi-collision pairs of
// /multi/test, split into multiple similar and multiple different by their
// synthesized sequence's seq_similar). The pairs are the builder's, scored
// through infer::CorrespondenceNet, the network inference runs.
#include <filesystem>
#include <string>
#include <vector>

#include "fbd/eval/experiment.h"
#include "fbd/infer/correspondence_net.h"

namespace fbd::eval {

struct PairRow {
  std::string set;  // single, multi_similar, multi_different
  int kind = 0;     // 0 valid; 1 the same recording's audio without an impact; 2 another object's
  int label = 0;    // 1 valid, 0 invalid
  float probability = 0;  // MAVNet's pair probability
  std::string sequence;   // id of the frame's sequence (/index/sequences)
  int frame = 0;          // frame index in that sequence
};

// Every test pair of the store (store.h5 or its folder) scored by `net`, in
// store order: /pairs/test, then /multi/test (which older stores may lack).
// Rows are read and scored in blocks, so a large store is never held whole.
// `max_pairs_per_set` > 0 keeps the first that many of each set. Throws
// fbd::Error (input) naming the store when it has no /pairs/test or a row
// refers to a sequence, frame or synthesized sequence it does not hold.
std::vector<PairRow> score_test_pairs(const std::filesystem::path& store,
                                      const infer::CorrespondenceNet& net,
                                      int max_pairs_per_set = 0);

// A pair is called valid when its probability exceeds `threshold` (as
// --pair-threshold is applied at inference). precision, recall and accuracy
// are NaN where undefined (nothing called valid, no valid pairs, no pairs).
struct CorrespondenceSummary {
  std::string set;
  int n = 0, tp = 0, fp = 0, fn = 0, tn = 0;
  double precision = 0, recall = 0, accuracy = 0;
};
// One row per set of correspondence_groups(): single, multi_similar,
// multi_different, then all; a set without pairs has n = 0.
std::vector<CorrespondenceSummary> summarize_pairs(const std::vector<PairRow>& rows,
                                                   double threshold);

// Writes dir/pairs.csv (one row per pair), dir/summary.csv (one row per set)
// and dir/table.md (the heading of every experiment's table, then set | n |
// precision | recall | accuracy and the study's precision and recall), each
// atomically; `dir` is created when missing.
void write_correspondence_experiment(const Experiment& e, const std::vector<PairRow>& rows,
                                     double threshold, const std::filesystem::path& dir,
                                     bool simulated, const std::string& provenance);

}  // namespace fbd::eval
