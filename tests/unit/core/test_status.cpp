#include <gtest/gtest.h>

#include <set>
#include <string>

#include "flight/core/status.hpp"

namespace flight {
namespace {

TEST(Status, EveryStatusHasItsOwnOneLineMessage) {
  std::set<std::string> seen;
  for (int s = 0; s <= static_cast<int>(kLastStatus); ++s) {
    const std::string m = statusMessage(static_cast<Status>(s));
    EXPECT_FALSE(m.empty());
    EXPECT_EQ(m.find('\n'), std::string::npos);
    EXPECT_NE(m, "unknown status") << "status " << s << " has no message";
    EXPECT_TRUE(seen.insert(m).second) << "duplicate message: " << m;
  }
}

}  // namespace
}  // namespace flight
