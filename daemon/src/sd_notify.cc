// SPDX-License-Identifier: BSD-3-Clause
#include "sd_notify.h"

#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstddef>
#include <cstdlib>
#include <cstring>

namespace gads::gadsd {

NotifyResult SdNotifyTo(const std::string& socket_path, const std::string& state, std::string* error) {
  auto fail = [&](const std::string& why) {
    if (error) *error = "NOTIFY_SOCKET=" + socket_path + ": " + why;
    return NotifyResult::kFailed;
  };
  if (socket_path.empty()) return NotifyResult::kNotRequested;
  if (socket_path[0] != '/' && socket_path[0] != '@') {
    return fail("expected an absolute path or @abstract name (other kinds, e.g. vsock, are not supported)");
  }
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  if (socket_path.size() >= sizeof(address.sun_path)) {
    return fail("longer than " + std::to_string(sizeof(address.sun_path) - 1) + " bytes");
  }
  std::memcpy(address.sun_path, socket_path.data(), socket_path.size());
  socklen_t length = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + socket_path.size());
  if (socket_path[0] == '@') {
    address.sun_path[0] = '\0';  // abstract namespace: no trailing NUL in the length
  } else {
    ++length;  // a path: include its NUL
  }
  const int fd = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return fail(std::string("socket: ") + std::strerror(errno));
  const ssize_t sent = sendto(fd, state.data(), state.size(), MSG_NOSIGNAL,
                              reinterpret_cast<const sockaddr*>(&address), length);
  const int send_errno = errno;
  close(fd);
  if (sent < 0) return fail(std::string("send: ") + std::strerror(send_errno));
  if (static_cast<size_t>(sent) != state.size()) return fail("short send");
  return NotifyResult::kSent;
}

NotifyResult SdNotify(const std::string& state, std::string* error) {
  const char* socket_path = std::getenv("NOTIFY_SOCKET");
  return SdNotifyTo(socket_path ? socket_path : "", state, error);
}

}  // namespace gads::gadsd
