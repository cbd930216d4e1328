/// @file
/// @brief gears as a library, live: feed a task's frames one at a time to a
/// StreamingSynthesizer, as a VR or teleoperation program feeds its tracker's, and take each
/// hand pose as soon as it is final.
///
///     stream_task TASK.json OUT.npz [LOOKAHEAD]
///
/// LOOKAHEAD: the future frames a window waits for (default 0: the lowest latency; -1: all of
/// them, which equals offline synthesis). Prints how many frames after its input each answer
/// came at the most, and writes the whole stream to OUT.npz.
#include <algorithm>
#include <cstdio>
#include <cstdlib>

#include "gears/core/error.hpp"
#include "gears/core/sequence.hpp"
#include "gears/core/thread_env.hpp"
#include "gears/hand/default_hand.hpp"
#include "gears/io/sequence_io.hpp"
#include "gears/nn/checkpoint.hpp"
#include "gears/synth/streaming.hpp"

int main(int argc, char** argv) {
  // LibTorch's OpenMP and OpenBLAS pools spin while idle unless told otherwise before they load:
  // this restarts the program once with them quiet (several times faster on a busy laptop), as
  // the gears command does (core/thread_env.hpp).
  gears::restart_with_quiet_thread_pools(argv);
  if (argc != 3 && argc != 4) {
    std::fprintf(stderr, "usage: %s TASK.json OUT.npz [LOOKAHEAD]\n", argv[0]);
    return 2;
  }
  return gears::run_reporting_errors([&] {  // bad input: "error: …" naming file, key, frame
    gears::Sequence task = gears::read_task(argv[1]);
    const gears::TriangleMesh mesh = gears::task_object(argv[1], task, "", "");
    gears::Checkpoint model = gears::load_checkpoint(gears::shipped_model("stream_task"));
    const gears::HandModel hand = gears::load_hand_or_default("", "right");
    gears::SynthesisOptions options;
    options.hand_betas = task.hand_betas;  // a calibrated hand's shape, when the task has one
    const int lookahead = argc == 4 ? std::atoi(argv[3]) : 0;
    gears::StreamingSynthesizer stream(mesh, model, hand, task.side, task.fps, options, lookahead);

    // The frames as a tracker would give them: world poses of the wrist and the object.
    const gears::Trajectory wrist = task.wrist_trajectory(), object = task.object_trajectory();
    gears::Sequence all;  // the whole stream, to write: the task's rate, side and mesh
    all.fps = task.fps;
    all.side = task.side;
    all.obj_mesh = gears::relative_mesh_path(gears::resolve_obj_mesh(argv[1], task), argv[2]);
    all.obj_mesh_unit = task.obj_mesh_unit;
    int largest_delay = 0;
    for (int t = 0; t < task.num_frames(); ++t) {
      const gears::Sequence done = stream.push(wrist.poses[t], object.poses[t]);
      if (done.num_frames() > 0) {  // frames frames_out() - n ... frames_out() - 1, final now
        largest_delay = std::max(largest_delay, t - (stream.frames_out() - done.num_frames()));
        gears::append_frames(all, done);
      }
    }
    gears::append_frames(all, stream.finish());  // the rest, once the input has ended
    gears::write_sequence(argv[2], all);
    std::printf(
        "%s: %d frames streamed; each answered at most %d frames after it came in "
        "(the bound: %d)\n",
        argv[2], all.num_frames(), largest_delay, stream.latency_frames());
    return 0;
  });
}
