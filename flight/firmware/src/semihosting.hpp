#pragma once
// ARM semihosting (BKPT 0xAB on M-profile): console output and exit status through the
// debugger or QEMU (-semihosting-config enable=on,target=native). No UART driver, so the
// same image runs on any Cortex-M4 board model.
#include <cstdint>

namespace firmware::semihosting {

void write(const char* text);  // NUL-terminated
// Ends the program with `status` as QEMU's exit code (SYS_EXIT_EXTENDED).
[[noreturn]] void exit(int status);

// Line builder: fixed buffer, no printf (newlib-nano's printf has no floats and pulls
// malloc); floats are printed as their IEEE bits so the host can compare exactly.
class Line {
 public:
  Line& str(const char* s);
  Line& u32(uint32_t v);
  Line& i32(int32_t v);
  Line& hex32(uint32_t v);  // 8 digits, no prefix
  Line& f32bits(float v);   // hex32 of the bit pattern
  void flush();             // appends '\n' and writes
 private:
  char buf_[192]{};
  unsigned len_ = 0;
};

}  // namespace firmware::semihosting
