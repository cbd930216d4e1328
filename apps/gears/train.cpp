/// @file
/// @brief `gears train --config C --data DIR -o RUN_DIR`: trains GEARS (DESIGN §5), on one
/// process, several local processes (--nproc) or across machines (--rank/--world-size/...).
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <thread>

#include "commands.hpp"
#include "gears/core/error.hpp"
#include "gears/core/log.hpp"
#include "gears/core/paths.hpp"
#include "gears/data/dataset.hpp"
#include "gears/hand/default_hand.hpp"
#include "gears/hand/torch_ik.hpp"
#include "gears/train/trainer.hpp"

extern char** environ;

namespace gears::cli {

namespace {

struct TrainArgs {
  std::string config = "cpu-small";
  std::string data, run_dir, hand, device, hold_out_fold, init_from;
  std::vector<std::string> heldout_init;
  bool resume = false, init_only = false, freeze_init = false;
  int epochs = -1, max_batches = -1, threads = 0, nproc = 1;
  DistributedOptions dist = DistributedOptions::from_env();
};

/// A config name ("cpu-small") is looked up in the source tree's configs/; a path is a path.
std::string resolve_config(const std::string& c) {
  namespace fs = std::filesystem;
  if (fs::exists(c)) return c;
  const fs::path shipped = fs::path(assets_dir()) / ".." / "configs" / (c + ".json");
  GEARS_CHECK(fs::exists(shipped), "train: config '", c,
              "' is neither a file nor a shipped config (", shipped.lexically_normal().string(),
              ")");
  return shipped.lexically_normal().string();
}

/// This process's command line, as the kernel keeps it.
std::vector<std::string> own_command_line() {
  std::ifstream in("/proc/self/cmdline", std::ios::binary);
  std::vector<std::string> args;
  for (std::string arg; std::getline(in, arg, '\0');) args.push_back(arg);
  return args;
}

/// Re-runs this command as `n` local ranks (RANK/WORLD_SIZE/MASTER_* in their environment).
void spawn_local_ranks(int n, int port) {
  std::vector<std::string> args = own_command_line();
  std::vector<char*> argv;
  for (std::string& s : args) argv.push_back(s.data());
  argv.push_back(nullptr);
  std::vector<pid_t> children;
  for (int rank = 0; rank < n; ++rank) {
    std::vector<std::string> env_strings = {
        "RANK=" + std::to_string(rank), "WORLD_SIZE=" + std::to_string(n), "MASTER_ADDR=127.0.0.1",
        "MASTER_PORT=" + std::to_string(port), "GEARS_LOCAL_RANK_CHILD=1"};
    for (char** e = environ; *e; ++e) {
      const std::string kv = *e;
      if (kv.rfind("RANK=", 0) && kv.rfind("WORLD_SIZE=", 0) && kv.rfind("MASTER_", 0))
        env_strings.push_back(kv);
    }
    std::vector<char*> envp;
    for (std::string& s : env_strings) envp.push_back(s.data());
    envp.push_back(nullptr);
    pid_t pid = 0;
    GEARS_CHECK(
        posix_spawn(&pid, "/proc/self/exe", nullptr, nullptr, argv.data(), envp.data()) == 0,
        "train --nproc: cannot start rank ", rank);
    children.push_back(pid);
  }
  int failed = 0;
  for (pid_t pid : children) {
    int status = 0;
    waitpid(pid, &status, 0);
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) ++failed;
  }
  GEARS_CHECK(failed == 0, "train --nproc: ", failed, " of ", n, " ranks failed");
}

void run(const TrainArgs& a) {
  const bool child = std::getenv("GEARS_LOCAL_RANK_CHILD") != nullptr;
  if (a.nproc > 1 && !child) {
    spawn_local_ranks(a.nproc, a.dist.master_port);
    return;
  }
  ModelConfig config = load_model_config(resolve_config(a.config));
  if (!a.device.empty()) config.device = a.device;
  if (a.init_only) config.displacement.enabled = false;
  TrainOptions o;
  o.heldout_init = a.heldout_init;
  o.init_from = a.init_from;
  o.freeze_init = a.freeze_init;
  o.run_dir = a.run_dir;
  o.resume = a.resume;
  o.epochs = a.epochs;
  o.max_batches = a.max_batches;
  o.distributed = a.dist;
  const int cores = static_cast<int>(std::thread::hardware_concurrency());
  o.threads = a.threads > 0 ? a.threads : std::max(1, cores / std::max(1, a.dist.world_size));
  if (a.dist.rank != 0) set_quiet(true);
  o.dataset_summary = a.data;
  // The hand the data was made with (its IK template, and the shape basis of hand_betas).
  const HandModel hand = a.hand.empty() ? dataset_right_hand(Dataset::open(a.data))
                                        : load_hand_or_default(a.hand, "right");
  // The hand the data was made with gives every clip with hand_betas its known shape.
  TrainingSet train = load_training_set(a.data, "train", config, &hand);
  TrainingSet val = load_training_set(a.data, "val", config, &hand);
  if (!a.hold_out_fold.empty()) {
    int fold = -1, folds = 0;
    char trailing = 0;
    GEARS_CHECK(std::sscanf(a.hold_out_fold.c_str(), "%d/%d%c", &fold, &folds, &trailing) == 2,
                "train --hold-out-fold: expected K/N (e.g. 0/2), got '", a.hold_out_fold, "'");
    train.hold_out_fold(fold, folds);
    GEARS_CHECK(!train.sequences.empty(), "train --hold-out-fold ", a.hold_out_fold,
                ": no training sequence is left");
  }
  log_info("training on " + std::to_string(train.sequences.size()) + " sequences, validating on " +
           std::to_string(val.sequences.size()));
  Trainer trainer(config, std::move(train), std::move(val), rest_skeleton_tensor(hand), o);
  trainer.run();
  if (a.dist.rank == 0) std::cout << "checkpoints in " << a.run_dir << " (best.ckpt, last.ckpt)\n";
}

void add_train_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("train", "Train the GEARS networks on a gears dataset");
  static TrainArgs a;
  cmd->add_option("--config", a.config,
                  "Model config: a JSON file or a shipped name (cpu-small, paper)")
      ->capture_default_str();
  cmd->add_option("--data", a.data, "Dataset folder (gears make-data)")->required();
  cmd->add_option("-o,--output", a.run_dir, "Run folder: checkpoints, state, log.csv, loss.svg")
      ->required()
      ->check(output_folder());
  cmd->add_flag("--resume", a.resume, "Continue from RUN_DIR/state.pt");
  cmd->add_option("--epochs", a.epochs, "Number of epochs (default: the config's train.epochs)")
      ->check(at_least(1));
  cmd->add_option("--max-batches", a.max_batches, "Batches per epoch at most (smoke runs)")
      ->check(at_least(1));
  cmd->add_option("--device", a.device, "cpu, cuda or cuda:N (default: the config's)");
  cmd->add_flag("--init-only", a.init_only,
                "Train the JointInitNet alone (displacement stage off), e.g. a fold model");
  cmd->add_option("--hold-out-fold", a.hold_out_fold,
                  "K/N: leave out the training objects of cross-fitting fold K of N (a fold "
                  "model for --heldout-init)");
  cmd->add_option("--heldout-init", a.heldout_init,
                  "N fold checkpoints (trained with --hold-out-fold K/N, K = 0 … N-1, same "
                  "config): the displacement stage learns from the joints of the model that "
                  "never saw each window's object")
      ->expected(2, 64)
      ->check(CLI::ExistingFile);
  cmd->add_option("--init-from", a.init_from,
                  "Start from this checkpoint's weights (fine-tuning, e.g. the shipped model on "
                  "your data; same networks as --config; a new schedule)")
      ->check(CLI::ExistingFile);
  cmd->add_flag("--freeze-init", a.freeze_init,
                "Keep the JointInitNet as it is (with --init-from: as the checkpoint has it) and "
                "train the displacement stage alone");
  cmd->add_option("--threads", a.threads, "Torch threads per process (default: cores / processes)")
      ->check(at_least(1));
  cmd->add_option("--hand", a.hand,
                  "Right-hand model file for the IK template and the clips' hand_betas (default: "
                  "the dataset's hand, else the open hand)");
  cmd->add_option("--nproc", a.nproc, "Processes on this machine (data parallel over 127.0.0.1)")
      ->check(CLI::Range(1, 64));
  cmd->add_option("--rank", a.dist.rank, "This process's rank (or RANK)");
  cmd->add_option("--world-size", a.dist.world_size, "Number of processes (or WORLD_SIZE)");
  cmd->add_option("--master-addr", a.dist.master_addr, "Rank 0's address (or MASTER_ADDR)");
  cmd->add_option("--master-port", a.dist.master_port, "Rank 0's port (or MASTER_PORT)");
  cmd->callback([] { run(a); });
}

}  // namespace

GEARS_REGISTER_COMMAND("", "train", add_train_command);

}  // namespace gears::cli
