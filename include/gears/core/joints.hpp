/// @file
/// @brief The 21 hand joints in MANO order with tips appended (DESIGN §3).
#pragma once

#include <array>

namespace gears {

/// Number of skinned joints (wrist + 15 finger joints), MANO's kintree.
constexpr int kNumSkinJoints = 16;
/// Number of output joints: 16 skinned joints and 5 fingertips.
constexpr int kNumJoints = 21;
/// Number of fingers.
constexpr int kNumFingers = 5;

/// Joint names in gears order: 0 wrist · 1–3 index · 4–6 middle · 7–9 pinky · 10–12 ring ·
/// 13–15 thumb · 16 thumb tip · 17 index tip · 18 middle tip · 19 ring tip · 20 pinky tip.
extern const std::array<const char*, kNumJoints> kJointNames;

/// Parent of every joint (−1 for the wrist); a tip's parent is its finger's third joint.
constexpr std::array<int, kNumJoints> kJointParents = {-1, 0,  1, 2,  0,  4,  5, 0, 7,  8, 0,
                                                       10, 11, 0, 13, 14, 15, 3, 6, 12, 9};

/// Finger chains wrist → tip, in MANO finger order (index, middle, pinky, ring, thumb).
constexpr std::array<std::array<int, 5>, kNumFingers> kFingerChains = {{
    {0, 1, 2, 3, 17},
    {0, 4, 5, 6, 18},
    {0, 7, 8, 9, 20},
    {0, 10, 11, 12, 19},
    {0, 13, 14, 15, 16},
}};

/// Tip joint index for each tip vertex id in the hand file's order (thumb, index, middle,
/// ring, pinky).
constexpr std::array<int, kNumFingers> kTipJoints = {16, 17, 18, 19, 20};

/// OpenPose order (wrist, thumb 1–4, index 1–4, middle 1–4, ring 1–4, pinky 1–4):
/// kToOpenPose[i] is the gears joint stored at OpenPose position i.
constexpr std::array<int, kNumJoints> kToOpenPose = {0, 13, 14, 15, 16, 1,  2, 3, 17, 4, 5,
                                                     6, 18, 10, 11, 12, 19, 7, 8, 9,  20};

}  // namespace gears
