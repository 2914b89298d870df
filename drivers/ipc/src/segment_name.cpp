#include "softgrasp/ipc/segment_name.hpp"

#include <sys/mman.h>

#include <cerrno>
#include <climits>

#include "softgrasp/core/error.hpp"
#include "softgrasp/core/text.hpp"
#include "softgrasp/ipc/errors.hpp"

namespace softgrasp::ipc {

namespace {

bool is_word_char(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
}

void check_part(std::string_view what, std::string_view value) {
  if (value.empty()) throw core::InputError("ipc segment name: " + std::string(what) + " is empty");
  for (const char c : value) {
    if (!is_word_char(c)) {
      // Quoted with raw bytes escaped: the name may come from any file.
      throw core::InputError("ipc segment name: " + std::string(what) + " " + core::quote_token(value) +
                             " may contain only [A-Za-z0-9_-]");
    }
  }
}

}  // namespace

std::string segment_name(std::string_view cell, std::string_view channel) {
  check_part("cell", cell);
  check_part("channel", channel);
  std::string name = "/softgrasp.";
  name += cell;
  name += '.';
  name += channel;
  validate_segment_name(name);
  return name;
}

void validate_segment_name(std::string_view name) {
  // NAME_MAX applies to the name without the leading slash (it becomes a
  // file in /dev/shm).
  if (name.size() < 2 || name.front() != '/' || name.size() - 1 > NAME_MAX) {
    throw core::InputError("ipc segment name '" + std::string(name) + "': expected '/' followed by 1.." +
                           std::to_string(NAME_MAX) + " characters");
  }
  for (const char c : name.substr(1)) {
    if (!is_word_char(c) && c != '.') {
      throw core::InputError("ipc segment name '" + std::string(name) +
                             "': after the leading '/' only [A-Za-z0-9._-] are allowed");
    }
  }
}

bool unlink_segment(const std::string& name) noexcept { return shm_unlink(name.c_str()) == 0; }

}  // namespace softgrasp::ipc
