#include "fbd/dataset/single_pair_set.h"

#include <algorithm>
#include <string>

#include "fbd/core/seeded_draw.h"
#include "fbd/dataset/pairs.h"
#include "fbd/dataset/store_schema.h"

namespace fbd::dataset {

int append_single_pairs(const io::H5Store& part, const std::vector<SequenceRef>& refs, size_t index,
                        uint64_t seed, io::H5Store& store) {
  const SequenceRef& r = refs[index];
  const std::string pg = schema::part_pairs(r.id);
  if (!part.exists(pg)) return 0;
  const std::string out = schema::pairs(to_string(r.split));
  io::Dims d;
  auto audio = part.read<float>(schema::in(pg, schema::kAudio), &d);
  const auto kind = part.read<int32_t>(schema::in(pg, schema::kKind));
  std::vector<size_t> partners;
  for (size_t j = 0; j < refs.size(); ++j)
    if (j != index && refs[j].split == r.split && refs[j].object != r.object) partners.push_back(j);
  SeededDraw draw(mix_seed(seed, hash_text(r.id)));
  std::vector<int32_t> audio_seq(kind.size(), static_cast<int32_t>(index));
  std::vector<uint8_t> keep(kind.size(), 1);
  for (size_t k = 0; k < kind.size(); ++k) {
    if (kind[k] != static_cast<int32_t>(PairKind::kOtherImpact)) continue;
    if (partners.empty()) {
      keep[k] = 0;  // nobody else to borrow from: drop rather than mislabel
      continue;
    }
    const size_t j = partners[draw.index(partners.size())];
    std::vector<float> a = refs[j].a_impact;
    a.resize(d[1], 0.0f);
    std::copy(a.begin(), a.end(), audio.begin() + static_cast<long>(k * d[1]));
    audio_seq[k] = static_cast<int32_t>(j);
  }
  const uint64_t kept = static_cast<uint64_t>(std::count(keep.begin(), keep.end(), 1));
  if (kept == 0) return 0;
  auto select = [&](auto values, uint64_t row) {
    decltype(values) selected;
    for (size_t k = 0; k < keep.size(); ++k)
      if (keep[k])
        selected.insert(selected.end(), values.begin() + static_cast<long>(k * row),
                        values.begin() + static_cast<long>((k + 1) * row));
    return selected;
  };
  auto rows = [&](const char* name, auto tag) {
    using T = decltype(tag);
    io::Dims dd;
    auto v = part.read<T>(schema::in(pg, name), &dd);
    uint64_t row = 1;
    for (size_t q = 1; q < dd.size(); ++q) row *= dd[q];
    dd[0] = kept;
    store.append(schema::in(out, name), select(v, row), dd);
  };
  rows(schema::kFlow, int16_t{});
  rows(schema::kMask, uint8_t{});
  rows(schema::kLabel, uint8_t{});
  rows(schema::kKind, int32_t{});
  rows(schema::kFrame, int32_t{});
  store.append(schema::in(out, schema::kAudio), select(audio, d[1]), {kept, d[1]});
  store.append(schema::in(out, schema::kSequence),
               select(std::vector<int32_t>(kind.size(), static_cast<int32_t>(index)), 1), {kept});
  store.append(schema::in(out, schema::kAudioSequence), select(audio_seq, 1), {kept});
  return static_cast<int>(kept);
}

}  // namespace fbd::dataset
