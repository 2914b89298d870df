// The UR5e's published standard DH table (Universal Robots, "DH parameters
// for calculations of kinematics and dynamics"), with round limits.
#include <numbers>

#include "softgrasp/kinematics/arm_model.hpp"

namespace softgrasp::kinematics {

ArmParameters ur5e_parameters() {
  constexpr double kPi = std::numbers::pi;
  constexpr std::array<DhParameters, kNumJoints> kDh{{
      {0.0, kPi / 2, 0.1625, 0.0},
      {-0.425, 0.0, 0.0, 0.0},
      {-0.3922, 0.0, 0.0, 0.0},
      {0.0, kPi / 2, 0.1333, 0.0},
      {0.0, -kPi / 2, 0.0997, 0.0},
      {0.0, 0.0, 0.0996, 0.0},
  }};
  // The elbow (joint 2) is limited to ±π by its cable routing; the others turn ±2π.
  ArmParameters p;
  for (std::size_t i = 0; i < kDh.size(); ++i) {
    const double range = i == 2 ? kPi : 2.0 * kPi;
    p.joints[i] = JointParameters{kDh[i], -range, range, kPi, 2.0 * kPi};
  }
  return p;
}

}  // namespace softgrasp::kinematics
