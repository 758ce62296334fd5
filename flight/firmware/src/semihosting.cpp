#include "semihosting.hpp"

#include <cstring>

namespace firmware::semihosting {
namespace {

constexpr uint32_t kSysWrite0 = 0x04;
constexpr uint32_t kSysExitExtended = 0x20;
constexpr uint32_t kAdpStoppedApplicationExit = 0x20026;

uint32_t call(uint32_t op, const void* arg) {
  register uint32_t r0 __asm__("r0") = op;
  register const void* r1 __asm__("r1") = arg;
  __asm__ volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}

}  // namespace

void write(const char* text) {
  (void)call(kSysWrite0, text);
}

void exit(int status) {
  // SYS_EXIT_EXTENDED carries the status; plain SYS_EXIT on 32-bit Arm only says
  // "stopped" and QEMU would exit 0 even on failure.
  const uint32_t block[2] = {kAdpStoppedApplicationExit, static_cast<uint32_t>(status)};
  (void)call(kSysExitExtended, block);
  for (;;) {
  }
}

Line& Line::str(const char* s) {
  while (*s != '\0' && len_ + 2 < sizeof buf_) buf_[len_++] = *s++;
  return *this;
}

Line& Line::u32(uint32_t v) {
  char tmp[11];
  int n = 0;
  do {
    tmp[n++] = static_cast<char>('0' + v % 10u);
    v /= 10u;
  } while (v != 0u);
  while (n > 0 && len_ + 2 < sizeof buf_) buf_[len_++] = tmp[--n];
  return *this;
}

Line& Line::i32(int32_t v) {
  if (v < 0) {
    str("-");
    return u32(0u - static_cast<uint32_t>(v));
  }
  return u32(static_cast<uint32_t>(v));
}

Line& Line::hex32(uint32_t v) {
  static const char kDigits[] = "0123456789abcdef";
  for (int shift = 28; shift >= 0 && len_ + 2 < sizeof buf_; shift -= 4) {
    buf_[len_++] = kDigits[(v >> shift) & 0xFu];
  }
  return *this;
}

Line& Line::f32bits(float v) {
  uint32_t bits;
  std::memcpy(&bits, &v, sizeof bits);
  return hex32(bits);
}

void Line::flush() {
  buf_[len_++] = '\n';
  buf_[len_] = '\0';
  write(buf_);
  len_ = 0;
}

}  // namespace firmware::semihosting
