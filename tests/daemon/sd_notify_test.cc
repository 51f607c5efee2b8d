// SPDX-License-Identifier: BSD-3-Clause
// gadsd's systemd readiness notification (daemon/src/sd_notify.h): the
// sd_notify(3) datagram reaches an AF_UNIX socket named by $NOTIFY_SOCKET
// (a path or an @abstract name); the in-process daemon sends READY=1 once
// started and STOPPING=1 when it stops; without $NOTIFY_SOCKET nothing fails.
#include "sd_notify.h"

#include <sys/socket.h>
#include <sys/time.h>
#include <sys/un.h>
#include <unistd.h>

#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>

#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>

#include "daemon_test_util.h"
#include "gads/daemon/daemon.h"

namespace gads {
namespace {

using gadsd::NotifyResult;

// A bound AF_UNIX datagram socket (a path, or abstract when the name starts
// with '@'), receiving with a timeout.
class NotifySocket {
 public:
  explicit NotifySocket(const std::string& name) : name_(name) {
    fd_ = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_un address{};
    address.sun_family = AF_UNIX;
    std::memcpy(address.sun_path, name.data(), name.size());
    socklen_t length = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + name.size());
    if (name[0] == '@') {
      address.sun_path[0] = '\0';
    } else {
      unlink(name.c_str());
      ++length;
    }
    bound_ = fd_ >= 0 && bind(fd_, reinterpret_cast<const sockaddr*>(&address), length) == 0;
    timeval timeout{5, 0};
    setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof(timeout));
  }
  ~NotifySocket() {
    if (fd_ >= 0) close(fd_);
    if (name_[0] == '/') unlink(name_.c_str());
  }
  bool bound() const { return bound_; }
  /// The next datagram ("" after 5 s without one).
  std::string Receive() {
    char buffer[4096];
    const ssize_t n = recv(fd_, buffer, sizeof(buffer), 0);
    return n > 0 ? std::string(buffer, static_cast<size_t>(n)) : std::string();
  }

 private:
  std::string name_;
  int fd_ = -1;
  bool bound_ = false;
};

std::string SocketPath(const char* tag) {
  return testing::TempDir() + "/notify_" + tag + "_" + std::to_string(getpid());
}

TEST(SdNotify, SendsOneDatagramToAPathSocket) {
  NotifySocket socket(SocketPath("path"));
  ASSERT_TRUE(socket.bound());
  std::string error;
  EXPECT_EQ(gadsd::SdNotifyTo(SocketPath("path"), "READY=1\nSTATUS=up", &error), NotifyResult::kSent)
      << error;
  EXPECT_EQ(socket.Receive(), "READY=1\nSTATUS=up");
}

TEST(SdNotify, SendsToAnAbstractSocketNamedWithAnAt) {
  const std::string name = "@gads_sd_notify_test_" + std::to_string(getpid());
  NotifySocket socket(name);
  ASSERT_TRUE(socket.bound());
  std::string error;
  EXPECT_EQ(gadsd::SdNotifyTo(name, "READY=1", &error), NotifyResult::kSent) << error;
  EXPECT_EQ(socket.Receive(), "READY=1");
}

TEST(SdNotify, UnsetIsNotRequestedAndBadSocketsFailWithAReason) {
  unsetenv("NOTIFY_SOCKET");
  EXPECT_EQ(gadsd::SdNotify("READY=1"), NotifyResult::kNotRequested);
  setenv("NOTIFY_SOCKET", "", 1);
  EXPECT_EQ(gadsd::SdNotify("READY=1"), NotifyResult::kNotRequested);
  std::string error;
  setenv("NOTIFY_SOCKET", "relative/socket", 1);
  EXPECT_EQ(gadsd::SdNotify("READY=1", &error), NotifyResult::kFailed);
  EXPECT_NE(error.find("NOTIFY_SOCKET=relative/socket"), std::string::npos) << error;
  error.clear();
  setenv("NOTIFY_SOCKET", (SocketPath("missing") + "/none").c_str(), 1);
  EXPECT_EQ(gadsd::SdNotify("READY=1", &error), NotifyResult::kFailed);
  EXPECT_NE(error.find("send:"), std::string::npos) << error;
  setenv("NOTIFY_SOCKET", ("/" + std::string(200, 'x')).c_str(), 1);
  EXPECT_EQ(gadsd::SdNotify("READY=1", &error), NotifyResult::kFailed);
  EXPECT_NE(error.find("longer than"), std::string::npos) << error;
  unsetenv("NOTIFY_SOCKET");
}

TEST(SdNotify, TheDaemonSendsReadyWhenStartedAndStoppingWhenStopped) {
  const std::string path = SocketPath("daemon");
  NotifySocket socket(path);
  ASSERT_TRUE(socket.bound());
  setenv("NOTIFY_SOCKET", path.c_str(), 1);
  ::lcm::LCM lcm("memq://");
  ASSERT_TRUE(lcm.good());
  GadsdConfig config = testing::TestConfig();
  {
    Daemon daemon(config, &lcm);
    daemon.Start();
    const std::string ready = socket.Receive();
    EXPECT_EQ(ready.rfind("READY=1\n", 0), 0u) << ready;
    EXPECT_NE(ready.find("STATUS=serving GADS_DEPTH"), std::string::npos) << ready;
    EXPECT_TRUE(daemon.Stop());
    EXPECT_EQ(socket.Receive().rfind("STOPPING=1", 0), 0u);
  }
  // Without NOTIFY_SOCKET the daemon starts and stops as before.
  unsetenv("NOTIFY_SOCKET");
  Daemon daemon(config, &lcm);
  daemon.Start();
  EXPECT_TRUE(daemon.Stop());
}

}  // namespace
}  // namespace gads
