#pragma once
// A number for an InputError message: 9 significant digits, "nan", "inf".

#include <cstdio>
#include <string>

namespace softgrasp::kinematics {

inline std::string number_text(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.9g", v);
  return text;
}

}  // namespace softgrasp::kinematics
