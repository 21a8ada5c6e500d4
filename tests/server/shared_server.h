// A test suite whose tests share one lightcast-server process (tests/server/server_process.h),
// started before its first test and stopped after its last: starting one per test would cost
// a second each. The suite derives from SharedServerTest<itself> and may declare a public
// `static std::vector<std::string> server_args()` with its flags.
#pragma once

#include <gtest/gtest.h>
#include <httplib.h>

#include <memory>
#include <string>
#include <vector>

#include "server_process.h"

namespace lightcast::testing {

template <class Suite>
class SharedServerTest : public ::testing::Test {
 public:
  static std::vector<std::string> server_args() { return {}; }

 protected:
  static void SetUpTestSuite() { server_ = std::make_unique<ServerProcess>(Suite::server_args()); }
  static void TearDownTestSuite() { server_.reset(); }

  static inline std::unique_ptr<ServerProcess> server_;
  std::unique_ptr<httplib::Client> client = server_->client();
};

}  // namespace lightcast::testing
