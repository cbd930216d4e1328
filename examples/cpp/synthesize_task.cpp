/// @file
/// @brief gears as a library: synthesize the hand of a task file, as `gears synthesize` does.
///
///     synthesize_task TASK.json OUT.npz
///
/// TASK is what README's "Your own scene" describes (examples/reach_task.py writes one). The
/// program reads it, loads the shipped model and the open hand, synthesizes and fits the hand,
/// writes OUT.npz (for `gears export`, `gears eval`, numpy) and prints the last frame's
/// fingertips. Link it with gears::gears (examples/cpp/CMakeLists.txt).
#include <cstdio>

#include "gears/core/error.hpp"
#include "gears/core/joints.hpp"
#include "gears/core/thread_env.hpp"
#include "gears/hand/default_hand.hpp"
#include "gears/io/sequence_io.hpp"
#include "gears/nn/checkpoint.hpp"
#include "gears/synth/synthesize.hpp"

int main(int argc, char** argv) {
  // LibTorch's OpenMP and OpenBLAS pools spin while idle unless told otherwise before they load:
  // this restarts the program once with them quiet (several times faster on a busy laptop), as
  // the gears command does (core/thread_env.hpp).
  gears::restart_with_quiet_thread_pools(argv);
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s TASK.json OUT.npz\n", argv[0]);
    return 2;
  }
  return gears::run_reporting_errors([&] {  // bad input: "error: …" naming file, key, frame
    // The inputs: wrist and object trajectories, and the object's mesh (metres, template frame).
    gears::Sequence task = gears::read_task(argv[1]);
    const gears::TriangleMesh mesh = gears::task_object(argv[1], task, /*mesh=*/"", /*unit=*/"");
    // The shipped model (assets/models) and the open right hand (a left task is mirrored to it).
    gears::Checkpoint model = gears::load_checkpoint(gears::shipped_model("synthesize_task"));
    const gears::HandModel hand = gears::load_hand_or_default("", "right");

    gears::SynthesisOptions options;  // the defaults of `gears synthesize`
    gears::SynthesisTimings times;
    const gears::Sequence out = gears::synthesize(task, mesh, model, hand, options, &times);
    gears::write_sequence(argv[2], out);

    std::printf("%s: %d frames in %.2f s (fitting %.2f s)\n", argv[2], out.num_frames(),
                times.total, times.fitting);
    const gears::Points joints = out.joints_at(out.num_frames() - 1);  // 21 x 3, DESIGN §3 order
    for (int k = gears::kNumJoints - 5; k < gears::kNumJoints; ++k)
      std::printf("%-10s %8.4f %8.4f %8.4f\n", gears::kJointNames[k], joints(k, 0), joints(k, 1),
                  joints(k, 2));
    return 0;
  });
}
