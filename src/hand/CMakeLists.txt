# The hand module is two libraries: gears::hand, the model, the open hand, MANO, mirroring, joint
# limits, analytic IK and posing in Eigen; gears::hand_torch, its LibTorch half (differentiable
# skinning, batched IK, hand fitting). Programs that only view, export or pose hands link the
# first alone and start without loading LibTorch (apps/gears: gears-light).
set(hand_torch_srcs torch_hand.cpp torch_ik.cpp fit_hand.cpp)
gears_module(hand DEPS gears::core gears::io gears::geometry PRIVATE_DEPS meshoptimizer::meshoptimizer
             EXCEPT ${hand_torch_srcs})
gears_module(hand_torch PART_OF hand SOURCES ${hand_torch_srcs} DEPS gears::hand ${TORCH_LIBRARIES})
