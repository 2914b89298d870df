#pragma once
// What every parser harness checks, and the entry point they all define.
//
// A harness feeds its input to one parser. Bad input must come back as a
// core::InputError whose message names the source and holds no raw bytes of
// the input (printable ASCII, or the UTF-8 of softgrasp's own text, never a
// control byte): check_message(). Anything else that escapes (std::bad_alloc,
// std::length_error, a YAML::Exception, a crash, a sanitizer report, an
// input that takes more than libFuzzer's -timeout) is a finding.
//
// The same harness source is built twice: with libFuzzer (clang,
// -fsanitize=fuzzer,address,undefined; the `fuzz` ctests) and, in every
// build, with replay_main.cpp, which feeds it the kept regression inputs
// (tests/fuzz/regressions/<harness>/; the `fuzz_replay` ctests).

#include <cstddef>
#include <cstdint>
#include <string_view>

#include "softgrasp/core/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);
/// Once before the first input (set-up of files the parser reads); every harness defines it.
extern "C" int LLVMFuzzerInitialize(int* argc, char*** argv);

namespace softgrasp::fuzz {

/// The input as bytes.
inline std::string_view as_text(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

/// Aborts (a finding) with `what` and the message, escaped.
[[noreturn]] void finding(std::string_view what, std::string_view message);

/// A parser's error message: names `source`, and is valid UTF-8 without
/// control bytes. Aborts otherwise.
void check_message(std::string_view message, std::string_view source);

/// Runs `parse`; a core::InputError is bad input (its message is checked),
/// anything else escapes. True if `parse` returned.
template <typename Parse>
bool parses(Parse&& parse, std::string_view source) {
  try {
    parse();
    return true;
  } catch (const core::InputError& e) {
    check_message(e.what(), source);
    return false;
  }
}

/// Reads fixed-size values off the front of an input (the DDS harness
/// builds samples from bytes); zeros once it is used up.
class ByteReader {
 public:
  ByteReader(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  template <typename T>
  T take() {
    T v{};
    unsigned char* out = reinterpret_cast<unsigned char*>(&v);
    for (std::size_t i = 0; i < sizeof(T) && pos_ < size_; ++i) out[i] = data_[pos_++];
    return v;
  }
  [[nodiscard]] std::size_t left() const { return size_ - pos_; }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
};

}  // namespace softgrasp::fuzz
