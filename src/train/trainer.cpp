/// @file
/// @brief The GEARS training loop.
#include "gears/train/trainer.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <future>
#include <optional>
#include <random>
#include <thread>
#include <utility>

#include "gears/core/error.hpp"
#include "gears/core/format.hpp"
#include "gears/core/joints.hpp"
#include "gears/core/log.hpp"
#include "gears/core/progress.hpp"
#include "gears/io/atomic_file.hpp"
#include "gears/nn/checkpoint.hpp"
#include "gears/train/finger_bending.hpp"
#include "gears/train/schedule.hpp"

namespace fs = std::filesystem;

namespace gears {

struct Trainer::Batch {
  std::vector<WindowInputs> inputs;
  torch::Tensor cube, trajectory, gt;  // [B,T,N,6], [B,T,F], [B,T,21,3]
  torch::Tensor gt_mean_hand;          // [B,T,21,3]: gt on the mean hand, JointInitNet's target
  std::vector<int> folds;              // with held-out inits: each window's object_fold
  std::vector<const WindowInputs*> pointers() const {
    std::vector<const WindowInputs*> p;
    for (const WindowInputs& w : inputs) p.push_back(&w);
    return p;
  }
};

namespace {

/// Each window's joints [B,T,21,3] with its fingers bent by one random set of bends, the same
/// in all its frames (train.init_bend): σ ~ U(0, max_sigma) per window, bends ~ N(0, σ²).
/// Draws from torch's generator, which train_epoch seeds per epoch.
torch::Tensor bend_initial_fingers(const torch::Tensor& joints, double max_sigma) {
  const int64_t B = joints.size(0), T = joints.size(1);
  const torch::Tensor sigma = torch::rand({B, 1, 1}) * max_sigma;
  const torch::Tensor bends = (torch::randn({B, kNumJoints, 3}) * sigma).contiguous();
  torch::Tensor out = joints.detach().to(torch::kCPU, torch::kFloat).contiguous().clone();
  float* p = out.data_ptr<float>();
  for (int64_t b = 0; b < B; ++b) {
    const FingerBends bend =
        Eigen::Map<const FingerBends>(bends.data_ptr<float>() + b * kNumJoints * 3, kNumJoints, 3);
    for (int64_t t = 0; t < T; ++t) {
      Eigen::Map<Points> j(p + (b * T + t) * kNumJoints * 3, kNumJoints, 3);
      j = bend_fingers(Points(j), bend);
    }
  }
  return out.to(joints.device());
}

/// Mean joint distance (m) over all joints of [B,T,21,3] tensors.
double mean_joint_error(const torch::Tensor& a, const torch::Tensor& b) {
  return (a.detach() - b).norm(2, -1).mean().item<double>();
}

/// A deterministic shuffle (our own Fisher–Yates: std::shuffle's algorithm is unspecified).
void shuffle(std::vector<WindowRef>& v, uint64_t seed) {
  std::mt19937_64 rng(seed);
  for (size_t i = v.size(); i > 1; --i) std::swap(v[i - 1], v[rng() % i]);
}

}  // namespace

Trainer::Trainer(const ModelConfig& config, TrainingSet train, TrainingSet val,
                 const torch::Tensor& rest_skeleton, TrainOptions options)
    : m_config(config),
      m_train(std::move(train)),
      m_val(std::move(val)),
      m_rest_skeleton(rest_skeleton.to(torch::kCPU, torch::kFloat)),
      m_options(std::move(options)) {
  GEARS_CHECK(!m_options.run_dir.empty(), "training needs a run folder (-o RUN_DIR)");
  GEARS_CHECK(m_rest_skeleton.sizes() == torch::IntArrayRef({21, 3}),
              "rest skeleton must be [21,3]");
  m_train.make_windows(m_config.train.window, m_config.train.stride);
  m_val.make_windows(m_config.train.window, m_config.train.window);
  GEARS_CHECK(!m_train.windows.empty(), "no training windows: the training split is empty");
  torch::set_num_threads(m_options.threads > 0
                             ? m_options.threads
                             : static_cast<int>(std::thread::hardware_concurrency()));
  fs::create_directories(m_options.run_dir);
  m_dist = std::make_unique<Distributed>(m_options.distributed);

  torch::manual_seed(m_config.train.seed);
  m_model = GearsModel(m_config);
  m_model->to(parse_device(m_config.device));
  GEARS_CHECK(!m_options.freeze_init || m_config.displacement.enabled,
              "--freeze-init trains the displacement stage alone, which this config turns off");
  if (!m_options.init_from.empty() && !m_options.resume) load_initial_weights();
  m_optimizer = std::make_unique<torch::optim::Adam>(
      trained_parameters(),
      torch::optim::AdamOptions(m_config.train.lr).weight_decay(m_config.train.weight_decay));
  m_dist->broadcast_parameters(m_model->parameters());
  load_heldout_models();
  if (m_options.resume) load_state();
}

void Trainer::load_initial_weights() {
  const Checkpoint c = load_checkpoint(m_options.init_from, m_config.device);
  check_same_architecture(m_config, c.config, m_options.init_from);
  torch::NoGradGuard no_grad;
  const auto theirs = c.model->named_parameters();
  for (auto& p : m_model->named_parameters()) p.value().copy_(theirs[p.key()]);
  const auto their_buffers = c.model->named_buffers();
  for (auto& b : m_model->named_buffers()) b.value().copy_(their_buffers[b.key()]);
}

std::vector<torch::Tensor> Trainer::trained_parameters() {
  if (!m_options.freeze_init) return m_model->parameters();
  for (torch::Tensor& p : m_model->joint_init()->parameters()) p.set_requires_grad(false);
  std::vector<torch::Tensor> params;
  for (const torch::Tensor& p : m_model->parameters())
    if (p.requires_grad()) params.push_back(p);
  return params;
}

void Trainer::load_heldout_models() {
  const std::vector<std::string>& paths = m_options.heldout_init;
  GEARS_CHECK(paths.size() != 1,
              "held-out initial joints need one checkpoint per fold, at least 2; got 1 (", paths[0],
              ")");
  const nlohmann::json sensors = model_config_to_json(m_config)["sensors"];
  for (size_t k = 0; k < paths.size(); ++k) {
    Checkpoint c = load_checkpoint(paths[k], m_config.device);
    const nlohmann::json theirs = model_config_to_json(c.config)["sensors"];
    GEARS_CHECK(theirs["cube"] == sensors["cube"] && theirs["trajectory"] == sensors["trajectory"],
                "held-out initial joints: ", paths[k],
                " has other cube or trajectory sensor settings than the model being trained; "
                "train the fold models with the same config");
    c.model->eval();
    m_heldout.push_back(c.model);
  }
}

torch::Tensor Trainer::heldout_init(const Batch& batch) const {
  torch::NoGradGuard no_grad;
  const int64_t B = batch.cube.size(0), T = batch.cube.size(1);
  torch::Tensor joints = torch::empty({B, T, 21, 3}, batch.cube.options());
  for (size_t k = 0; k < m_heldout.size(); ++k) {
    std::vector<int64_t> rows;
    for (size_t i = 0; i < batch.folds.size(); ++i)
      if (batch.folds[i] == static_cast<int>(k)) rows.push_back(static_cast<int64_t>(i));
    if (rows.empty()) continue;
    const torch::Tensor idx = torch::tensor(rows, torch::kLong).to(batch.cube.device());
    GearsModel model = m_heldout[k];  // a shared handle: forward is not const
    joints.index_copy_(0, idx,
                       model->init_forward(batch.cube.index_select(0, idx),
                                           batch.trajectory.index_select(0, idx)));
  }
  return joints;
}

Trainer::~Trainer() = default;

Trainer::Batch Trainer::make_batch(const TrainingSet& set, const std::vector<WindowRef>& refs,
                                   uint64_t seed) const {
  const int T = m_config.train.window;
  Batch batch;
  batch.inputs.reserve(refs.size());
  std::vector<torch::Tensor> gts, gts_mean;
  for (size_t i = 0; i < refs.size(); ++i) {
    const TrainingSequence& s = set.sequences[refs[i].first];
    const int start = refs[i].second;
    batch.inputs.push_back(prepare_window(s.wrist, s.object_trajectory, set.surfaces.at(s.object),
                                          start, T, m_config, seed + i));
    batch.inputs.back().rest = s.rest;
    if (!m_heldout.empty())
      batch.folds.push_back(object_fold(s.object, static_cast<int>(m_heldout.size())));
    auto window_of = [&](const MatrixXfR& joints) {
      MatrixXfR rows(T, joints.cols());
      for (int t = 0; t < T; ++t) rows.row(t) = joints.row(std::min(start + t, s.num_frames() - 1));
      return joints_to_wrist_frame(rows, batch.inputs.back().wrist);
    };
    gts.push_back(window_of(s.joints));
    gts_mean.push_back(s.rest.rows() ? window_of(s.mean_hand_joints) : gts.back());
  }
  const torch::Device device = parse_device(m_config.device);
  const auto ptrs = batch.pointers();
  batch.cube = stack_cube(ptrs).to(device);
  batch.trajectory = stack_trajectory(ptrs).to(device);
  batch.gt = torch::stack(gts).to(device);
  batch.gt_mean_hand = torch::stack(gts_mean).to(device);
  return batch;
}

EpochRecord Trainer::train_epoch(int epoch) {
  const auto t0 = std::chrono::steady_clock::now();
  m_model->train();
  if (m_options.freeze_init) m_model->joint_init()->eval();  // frozen: its inference behaviour
  torch::manual_seed(m_config.train.seed * 1000 +
                     static_cast<uint64_t>(epoch));  // dropout, per epoch
  std::vector<WindowRef> order = m_train.windows;
  shuffle(order, m_config.train.seed * 7919 + static_cast<uint64_t>(epoch));

  const int B = m_config.train.batch, W = m_dist->world_size(), r = m_dist->rank();
  int n_batches = static_cast<int>((order.size() + B - 1) / B);
  if (m_options.max_batches >= 0) n_batches = std::min(n_batches, m_options.max_batches);
  // This rank's slice of global batch b, and the sensor seed of its first window: window i
  // of a global batch draws with seed(b) + i on whichever rank it lands, so N ranks see the
  // same inputs as one process with the combined batch.
  auto slice_of = [&](int b) {
    const int begin = b * B, end = std::min<int>(begin + B, static_cast<int>(order.size()));
    const int n = end - begin, lo = begin + n * r / W, hi = begin + n * (r + 1) / W;
    const uint64_t seed =
        (m_config.train.seed + 1) * 1000003ULL + epoch * 10007ULL + b * 101ULL + (lo - begin);
    return std::make_pair(std::vector<WindowRef>(order.begin() + lo, order.begin() + hi), seed);
  };
  auto batch_of = [&](int b) {
    const auto [refs, seed] = slice_of(b);
    return make_batch(m_train, refs, seed);
  };

  EpochRecord rec;
  rec.epoch = epoch;
  double loss_sum = 0, init_sum = 0, refined_sum = 0;
  long long windows = 0;
  ProgressBar bar(n_batches, "epoch " + std::to_string(epoch), "batch");
  // Sensors of the next batch run in the background while the network trains on this one.
  std::future<Batch> next = std::async(std::launch::async, [&] { return batch_of(0); });
  using Clock = std::chrono::steady_clock;
  auto seconds_since = [](Clock::time_point t) {
    return std::chrono::duration<double>(Clock::now() - t).count();
  };
  for (int b = 0; b < n_batches; ++b) {
    auto t_wait = Clock::now();
    Batch batch = next.get();
    rec.sensor_wait_seconds += seconds_since(t_wait);
    if (b + 1 < n_batches)
      next = std::async(std::launch::async, [&, b] { return batch_of(b + 1); });
    const double lr =
        cosine_warm_restart_lr(epoch + static_cast<double>(b) / n_batches, m_config.train.lr,
                               m_config.train.lr_min, m_config.train.t0_epochs);
    for (auto& group : m_optimizer->param_groups())
      static_cast<torch::optim::AdamOptions&>(group.options()).lr(lr);

    GearsOutput out;
    {
      // Frozen: nothing flows back into the JointInitNet, so it need not record a graph.
      std::optional<torch::NoGradGuard> frozen;
      if (m_options.freeze_init) frozen.emplace();
      out.init = m_model->init_forward(batch.cube, batch.trajectory);
    }
    const auto t_sense = Clock::now();
    // Mean-hand joints onto each clip's own hand, then IK and the joint-local sensor there.
    const torch::Tensor on_hand =
        retarget_to_hands(out.init.detach(), batch.pointers(), m_rest_skeleton);
    torch::Tensor refine_input =
        m_heldout.empty()
            ? on_hand
            : retarget_to_hands(heldout_init(batch), batch.pointers(), m_rest_skeleton);
    if (m_config.train.init_bend > 0)
      refine_input = bend_initial_fingers(refine_input, m_config.train.init_bend);
    if (m_config.train.init_noise > 0) {
      torch::Tensor noise = torch::randn_like(on_hand) * m_config.train.init_noise;
      noise.select(2, 0).zero_();  // the wrist is an input
      refine_input = refine_input + noise;
    }
    GearsLoss loss;
    if (m_config.displacement.enabled) {
      // train.refine_passes > 1: each pass refines the previous one's joints (detached: IK
      // and sensing are not differentiable); L_disp is the mean over the passes.
      const int passes = m_config.train.refine_passes;
      torch::Tensor input = refine_input, disp_sum, total_sum;
      for (int p = 0; p < passes; ++p) {
        const auto t_pass = Clock::now();
        const LocalSensing sensing =
            sense_locally(input, batch.pointers(), m_rest_skeleton, m_config);
        rec.local_sensing_seconds += seconds_since(p == 0 ? t_sense : t_pass);
        out.refined = m_model->refine_forward(sensing, input);
        const GearsLoss l = m_model->loss(out, batch.gt, batch.gt_mean_hand);
        disp_sum = p == 0 ? l.disp : disp_sum + l.disp;
        total_sum = p == 0 ? l.total : total_sum + l.total;
        loss.init = l.init;
        input = out.refined.detach();
      }
      loss.disp = disp_sum / passes;
      loss.total = total_sum / passes;
    } else {
      out.refined = refine_input;  // JointInitNet alone (a fold model): nothing to sense for
      loss = m_model->loss(out, batch.gt, batch.gt_mean_hand);
    }
    m_optimizer->zero_grad();
    loss.total.backward();
    m_dist->average_gradients(m_model->parameters());
    m_optimizer->step();
    ++m_step;

    const int n = static_cast<int>(batch.inputs.size());
    const double l = loss.total.item<double>();
    loss_sum += l * n;
    init_sum += mean_joint_error(on_hand, batch.gt) * n;
    refined_sum += mean_joint_error(out.refined, batch.gt) * n;
    windows += n;
    rec.lr = lr;
    if (m_options.on_step) m_options.on_step(epoch, m_step, l);
    char post[96];
    std::snprintf(post, sizeof post, "loss %.3g  MPJPE %.1f mm", loss_sum / windows,
                  1e3 * refined_sum / windows);
    bar.set_postfix(post);
    bar.tick();
  }
  bar.finish();
  const double all = std::max(1.0, m_dist->sum(static_cast<double>(windows)));
  rec.train_loss = m_dist->sum(loss_sum) / all;
  rec.train_init_mpjpe = m_dist->sum(init_sum) / all;
  rec.train_mpjpe = m_dist->sum(refined_sum) / all;
  rec.step = m_step;
  rec.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  rec.windows_per_second = all / std::max(rec.seconds, 1e-9);
  return rec;
}

ValidationResult Trainer::validate() {
  ValidationResult v;
  if (m_val.windows.empty()) return v;
  m_model->eval();
  torch::NoGradGuard no_grad;
  const int B = m_config.train.batch, W = m_dist->world_size(), r = m_dist->rank();
  double init_sum = 0, refined_sum = 0;
  int windows = 0;
  for (size_t begin = 0; begin < m_val.windows.size(); begin += static_cast<size_t>(B) * W) {
    std::vector<WindowRef> refs;
    for (size_t i = begin + r;
         i < std::min(begin + static_cast<size_t>(B) * W, m_val.windows.size()); i += W)
      refs.push_back(m_val.windows[i]);
    if (refs.empty()) continue;
    Batch batch = make_batch(m_val, refs, 424242 + begin);  // fixed seeds: comparable epochs
    torch::Tensor joints = retarget_to_hands(m_model->init_forward(batch.cube, batch.trajectory),
                                             batch.pointers(), m_rest_skeleton);
    init_sum += mean_joint_error(joints, batch.gt) * refs.size();
    const int iterations =
        m_config.displacement.enabled ? std::max(1, m_config.inference.refine_iterations) : 0;
    for (int it = 0; it < iterations; ++it)
      joints = m_model->refine_forward(
          sense_locally(joints, batch.pointers(), m_rest_skeleton, m_config), joints);
    refined_sum += mean_joint_error(joints, batch.gt) * refs.size();
    windows += static_cast<int>(refs.size());
  }
  const double all = std::max(1.0, m_dist->sum(windows));
  v.windows = static_cast<int>(all);
  v.init_mpjpe = m_dist->sum(init_sum) / all;
  v.refined_mpjpe = m_dist->sum(refined_sum) / all;
  return v;
}

std::vector<EpochRecord> Trainer::run() {
  const int epochs = m_options.epochs >= 0 ? m_options.epochs : m_config.train.epochs;
  const fs::path dir(m_options.run_dir);
  for (int epoch = m_start_epoch; epoch < epochs; ++epoch) {
    EpochRecord rec = train_epoch(epoch);
    const ValidationResult v = validate();
    rec.val_init_mpjpe = v.init_mpjpe;
    rec.val_mpjpe = v.refined_mpjpe;
    m_records.push_back(rec);
    if (m_dist->is_main()) {
      const std::string val_text =
          v.windows == 0 ? "no validation clips (best.ckpt: the lowest training MPJPE)"
                         : "val MPJPE " + fixed(1e3 * rec.val_mpjpe, 2) + " mm (init " +
                               fixed(1e3 * rec.val_init_mpjpe, 2) + " mm)";
      log_info("epoch " + std::to_string(epoch) + ": loss " + std::to_string(rec.train_loss) +
               ", " + val_text + ", " + std::to_string(static_cast<int>(rec.windows_per_second)) +
               " windows/s (" +
               std::to_string(static_cast<int>(100 * rec.sensor_wait_seconds / rec.seconds)) +
               " % waiting for sensors, " +
               std::to_string(static_cast<int>(100 * rec.local_sensing_seconds / rec.seconds)) +
               " % local sensing)");
      nlohmann::json meta = {{"epoch", epoch},
                             {"step", m_step},
                             {"train_mpjpe_mm", 1e3 * rec.train_mpjpe},
                             {"train_init_mpjpe_mm", 1e3 * rec.train_init_mpjpe},
                             {"dataset", m_options.dataset_summary},
                             {"heldout_init", m_options.heldout_init}};
      if (v.windows > 0) {  // without validation clips there is no validation error to record
        meta["val_mpjpe_mm"] = 1e3 * rec.val_mpjpe;
        meta["val_init_mpjpe_mm"] = 1e3 * rec.val_init_mpjpe;
      }
      if (!m_options.init_from.empty()) meta["init_from"] = m_options.init_from;
      if (m_options.freeze_init) meta["freeze_init"] = true;
      save_checkpoint((dir / "last.ckpt").string(), m_model, m_config, meta);
      const double score = m_val.windows.empty() ? rec.train_mpjpe : rec.val_mpjpe;
      if (score < m_best_val) {
        m_best_val = score;
        save_checkpoint((dir / "best.ckpt").string(), m_model, m_config, meta);
      }
      write_training_csv((dir / "log.csv").string(), m_records);
      write_loss_curve_svg((dir / "loss.svg").string(), m_records);
      save_state(epoch + 1);
    }
    m_dist->barrier();
  }
  return m_records;
}

void Trainer::save_state(int next_epoch) const {
  torch::serialize::OutputArchive archive;
  torch::serialize::OutputArchive model_archive, optim_archive;
  m_model->save(model_archive);
  m_optimizer->save(optim_archive);
  archive.write("model", model_archive);
  archive.write("optimizer", optim_archive);
  archive.write("next_epoch", torch::tensor(static_cast<int64_t>(next_epoch)));
  archive.write("step", torch::tensor(static_cast<int64_t>(m_step)));
  archive.write("best", torch::tensor(m_best_val, torch::kDouble));
  write_atomic((fs::path(m_options.run_dir) / "state.pt").string(),
               [&](const std::string& tmp) { archive.save_to(tmp); });
}

void Trainer::load_state() {
  const fs::path path = fs::path(m_options.run_dir) / "state.pt";
  if (!fs::exists(path)) {
    log_warn("--resume: no " + path.string() + " yet; starting from scratch");
    return;
  }
  torch::serialize::InputArchive archive, model_archive, optim_archive;
  archive.load_from(path.string());
  archive.read("model", model_archive);
  archive.read("optimizer", optim_archive);
  m_model->load(model_archive);
  m_optimizer->load(optim_archive);
  torch::Tensor t;
  archive.read("next_epoch", t);
  m_start_epoch = static_cast<int>(t.item<int64_t>());
  archive.read("step", t);
  m_step = t.item<int64_t>();
  archive.read("best", t);
  m_best_val = t.item<double>();
  const fs::path csv = fs::path(m_options.run_dir) / "log.csv";
  if (fs::exists(csv)) {
    m_records = read_training_csv(csv.string());
    m_records.resize(std::min<size_t>(m_records.size(), m_start_epoch));
  }
  log_info("resuming at epoch " + std::to_string(m_start_epoch) + ", step " +
           std::to_string(m_step));
}

}  // namespace gears
