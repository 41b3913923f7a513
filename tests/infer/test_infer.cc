// The inference pipeline's seams: a model file run by inference gives what
// the trained network gives on the training rows it was cut from, and the
// pipeline refuses what would let a distance in.
#include <gtest/gtest.h>
#include <torch/torch.h>
#include <unistd.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "../train/tiny_store.h"
#include "fbd/core/error.h"
#include "fbd/core/log.h"
#include "fbd/infer/correspondence_net.h"
#include "fbd/infer/depth_estimator.h"
#include "fbd/infer/mavnet_masks.h"
#include "fbd/infer/pipeline.h"
#include "fbd/infer/segmentation_cache.h"
#include "fbd/io/h5_store.h"
#include "fbd/models/mavnet.h"
#include "fbd/train/depth_model.h"
#include "fbd/train/model_file.h"
#include "fbd/train/model_options.h"
#include "fbd/train/pair_tensor.h"
#include "fbd/train/trainer.h"

namespace fbd::infer {
namespace {
namespace fs = std::filesystem;

class InferTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    log::set_level(log::Level::kWarn);
    root_ = new fs::path(fs::temp_directory_path() / ("fbd_infer_" + std::to_string(::getpid())));
    fs::remove_all(*root_);
    fs::create_directories(*root_);
    train::testing::write_tiny_store(*root_ / "store.h5");
    for (const char* task : {"mavnet", "depth"}) {
      train::TrainConfig c;
      c.task = task;
      c.data = *root_ / "store.h5";
      c.out = *root_ / task;
      c.epochs = 1;
      c.batch_size = 8;
      c.val_share = 0.2;
      train::testing::use_tiny_networks(c);
      train::train(c);
    }
  }
  static void TearDownTestSuite() {
    if (!std::getenv("FBD_KEEP_TEST_FILES")) fs::remove_all(*root_);
    delete root_;
  }
  static fs::path* root_;
};
fs::path* InferTest::root_ = nullptr;

// The depth a model file gives on a recording equals the network's output
// on the store's training input for the same contact: inference cuts the
// same samples and sets the same highlight.
TEST_F(InferTest, DepthEstimatorCutsTheTrainingInput) {
  const fs::path model = *root_ / "depth" / "model.pt";
  const DepthEstimator estimator(model);
  EXPECT_EQ(estimator.variant(), "direct");
  const train::ModelInfo info = train::read_model_info(model);
  const train::DepthModelOptions o = train::depth_model_options_from_json(info.options_json);
  train::DepthModel net(o);
  train::load_model_weights(model, *net, train::Task::kDepth);
  net->eval();
  torch::NoGradGuard no_grad;

  const io::H5Store store = io::H5Store::open_read(*root_ / "store.h5");
  std::vector<uint64_t> dims;
  const auto audio = store.read_rows<float>("/depth/train/audio", 0, 3, &dims);
  const auto video = store.read<int32_t>("/depth/train/video_sample");
  const size_t length = dims[1];
  for (size_t row = 0; row < 3; ++row) {
    io::AudioTrack track;
    track.sample_rate_hz = static_cast<int>(train::testing::kRateHz);
    track.t_start_s = 1.25;  // the clip's own timeline need not start at 0
    track.samples.assign(audio.begin() + static_cast<long>(row * length),
                         audio.begin() + static_cast<long>((row + 1) * length));
    const double t_video = track.t_start_s + video[row] / train::testing::kRateHz;
    const torch::Tensor clip =
        torch::from_blob(track.samples.data(), {1, static_cast<int64_t>(length)}, torch::kFloat)
            .clone();
    const train::DepthInput in = train::make_depth_input(clip, {video[row]}, {0}, o);
    const double expected =
        net->depth_from_output(net->forward(in.input).reshape({-1}), in.video_offset_m)[0]
            .item<double>();
    EXPECT_NEAR(estimator.depth_m(track, t_video), expected, 1e-4) << "row " << row;
  }
  io::AudioTrack slow;
  slow.sample_rate_hz = 44100;
  slow.samples.assign(44100, 0.f);
  EXPECT_THROW(estimator.depth_m(slow, 0.5), Error) << "another audio rate is refused";
}

TEST_F(InferTest, TwoDepthModelsOfOneVariantAreRefused) {
  auto d = std::make_shared<const DepthEstimator>(*root_ / "depth" / "model.pt");
  PipelineOptions o;
  o.masks = MaskMethod::kAutomatic;
  EXPECT_NO_THROW(Pipeline(o, nullptr, {d}));
  EXPECT_THROW(Pipeline(o, nullptr, {d, d}), Error);
}

TEST_F(InferTest, ModelFilesOfAnotherTaskAreRefusedByName) {
  const fs::path depth = *root_ / "depth" / "model.pt";
  const fs::path mavnet = *root_ / "mavnet" / "model.pt";
  try {
    CorrespondenceNet net(depth);
    FAIL() << "a depth model loaded as MAVNet";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(depth.string()), std::string::npos) << e.what();
  }
  EXPECT_THROW(DepthEstimator{mavnet}, Error);
}

// MAVNet's probability for a store pair equals the network's on the same
// rows through the training's input functions.
TEST_F(InferTest, CorrespondenceNetScoresAStorePairAsTheNetworkDoes) {
  const fs::path model = *root_ / "mavnet" / "model.pt";
  const CorrespondenceNet scorer(model);
  const train::ModelInfo info = train::read_model_info(model);
  const auto json = nlohmann::json::parse(info.options_json);
  models::MavNet net(train::mavnet_options_from_json(json.at("network").dump()));
  train::load_model_weights(model, *net, train::Task::kMavNet);
  net->eval();
  torch::NoGradGuard no_grad;

  const io::H5Store store = io::H5Store::open_read(*root_ / "store.h5");
  const auto sequences = store.read_strings("/index/sequences");
  const auto frame = store.read<int32_t>("/pairs/train/frame");
  const auto sequence = store.read<int32_t>("/pairs/train/sequence");
  std::vector<uint64_t> fd, ad, cd;
  const auto flow = store.read_rows<int16_t>("/pairs/train/flow", 0, 1, &fd);
  const auto audio = store.read_rows<float>("/pairs/train/audio", 0, 1, &ad);
  const auto crops = store.read<uint8_t>(
      "/sequences/" + sequences[static_cast<size_t>(sequence[0])] + "/frames_crop", &cd);
  const int c = static_cast<int>(fd[1]);
  clip::PairInput pair;
  pair.rgb = cv::Mat(c, c, CV_8UC3,
                     const_cast<uint8_t*>(crops.data()) + static_cast<size_t>(frame[0]) * c * c * 3)
                 .clone();
  cv::Mat stored(c, c, CV_16SC2, const_cast<int16_t*>(flow.data()));
  stored.convertTo(pair.flow, CV_32FC2, 1.0 / 64.0);
  const std::vector<float> sound(audio.begin(), audio.end());
  const PairScore got = scorer.score({pair}, {sound}).front();

  const torch::Tensor rgb = torch::from_blob(pair.rgb.data, {1, c, c, 3}, torch::kByte);
  const torch::Tensor fl =
      train::dequantise_flow(torch::from_blob(const_cast<int16_t*>(flow.data()), {1, c, c, 2},
                                              torch::kShort));
  const torch::Tensor input =
      train::resize_rgbf(train::rgbf_batch(rgb, fl), json.at("input_size").get<int64_t>());
  const auto y = net->forward(
      input, torch::from_blob(const_cast<float*>(sound.data()),
                              {1, static_cast<int64_t>(sound.size())}, torch::kFloat));
  EXPECT_NEAR(got.pair_probability, torch::sigmoid(y.label_logit)[0].item<float>(), 1e-5);
  EXPECT_EQ(got.mask.size(), cv::Size(c, c));
}

// A window where no frame pairs with the sound has no mask, and the reason
// says so; masks that exist lie inside the proposal's crop.
TEST_F(InferTest, MavnetMasksNeedAPairedFrame) {
  auto net = std::make_shared<const CorrespondenceNet>(*root_ / "mavnet" / "model.pt");
  io::AudioTrack track;
  track.sample_rate_hz = static_cast<int>(train::testing::kRateHz);
  track.samples.assign(48000, 0.f);
  for (size_t i = 24000; i < 26000; ++i)
    track.samples[i] = static_cast<float>(0.5 * std::exp(-(i - 24000.0) / 300) * std::sin(i * 0.3));
  // A bright square falling across a textured background, 240 fps.
  clip::FrameWindow w;
  cv::RNG rng(3);
  cv::Mat background(180, 320, CV_8UC3);
  rng.fill(background, cv::RNG::UNIFORM, 60, 120);
  cv::GaussianBlur(background, background, {5, 5}, 1.5);
  for (int k = 0; k < 48; ++k) {
    cv::Mat f = background.clone();
    const int y = 20 + std::min(k, 30) * 3;
    cv::rectangle(f, {150, y, 14, 14}, {40, 200, 240}, cv::FILLED);
    w.bgr.push_back(f);
    w.t_s.push_back(0.4 + k / 240.0);
  }
  const clip::ContactPrior prior = clip::prior_from_max_distance(0.5, 10, 343, 0.005);
  MavnetMaskOptions o;
  o.crop_size = 32;
  o.impact_clip_s = 1024 / train::testing::kRateHz;  // the tiny store's impact clips
  o.pair_threshold = 1.0 - 1e-9;                     // no frame can pass
  const MavnetMasks strict(net, track, o);
  const vision::MovingRegion none = strict.masks(w, prior);
  EXPECT_EQ(none.found_frames, 0);
  ASSERT_EQ(strict.log().size(), 1u);
  EXPECT_EQ(strict.log()[0].pair_probability.size(), w.size());
  EXPECT_NE(strict.log()[0].reason.find("paired"), std::string::npos) << strict.log()[0].reason;
  EXPECT_FALSE(strict.log()[0].box.empty()) << "the moving square gives a proposal";

  o.pair_threshold = 1e-9;  // every frame passes
  const MavnetMasks open(net, track, o);
  const vision::MovingRegion some = open.masks(w, prior);
  const cv::Rect box = open.log()[0].box;
  for (size_t k = 0; k < some.masks.size(); ++k)
    if (!some.masks[k].empty()) {
      EXPECT_EQ(cv::countNonZero(some.masks[k]), cv::countNonZero(some.masks[k](box)));
      EXPECT_EQ(some.boxes[k] & box, some.boxes[k]);
    }
}

// Two runs over one recording share its segmentations; a caller that edits
// its masks does not change the next run's.
TEST(SegmentationCache, SegmentsAWindowOnceAndHandsOutCopies) {
  clip::FrameWindow w;
  cv::Mat background(120, 160, CV_8UC3);
  cv::RNG rng(5);
  rng.fill(background, cv::RNG::UNIFORM, 60, 120);
  cv::GaussianBlur(background, background, {5, 5}, 1.5);
  for (int k = 0; k < 24; ++k) {
    cv::Mat f = background.clone();
    cv::rectangle(f, {70, 10 + 3 * k, 10, 10}, {40, 200, 240}, cv::FILLED);
    w.bgr.push_back(f);
    w.t_s.push_back(k / 240.0);
  }
  SegmentationCache cache;
  vision::MovingRegion first = cache.segment(w, 12);
  ASSERT_GT(first.found_frames, 0);
  const vision::MovingRegion direct = vision::segment_moving_region(w.bgr, 12);
  EXPECT_EQ(first.union_box, direct.union_box);
  for (cv::Mat& m : first.masks)
    if (!m.empty()) m.setTo(0);
  const vision::MovingRegion second = cache.segment(w, 12);
  EXPECT_EQ(second.found_frames, direct.found_frames);
  for (size_t k = 0; k < second.masks.size(); ++k) {
    if (direct.masks[k].empty()) continue;
    EXPECT_EQ(cv::countNonZero(second.masks[k]), cv::countNonZero(direct.masks[k])) << k;
  }
}

TEST(Pipeline, RefusesADistanceAndMavnetMasksWithoutANetwork) {
  PipelineOptions o;
  o.chain.distance_m = 10;
  EXPECT_THROW(Pipeline(o, nullptr, {}), Error);
  o.chain.distance_m.reset();
  o.masks = MaskMethod::kMavnet;
  EXPECT_THROW(Pipeline(o, nullptr, {}), Error);
  o.masks = MaskMethod::kAutomatic;
  EXPECT_NO_THROW(Pipeline(o, nullptr, {}));
  EXPECT_EQ(parse_mask_method("mavnet"), MaskMethod::kMavnet);
  EXPECT_THROW(parse_mask_method("lidar"), Error);
}

}  // namespace
}  // namespace fbd::infer
