// SPDX-License-Identifier: BSD-3-Clause
#pragma once
/// @file
/// systemd's readiness notification (sd_notify(3)), written here from its
/// documented datagram protocol instead of linking libsystemd: when
/// $NOTIFY_SOCKET names an AF_UNIX socket (a path, or "@name" for the
/// abstract namespace), the state ("READY=1", "STOPPING=1", "STATUS=...",
/// newline-separated) is sent to it as one datagram. Unset: nothing is sent
/// and nothing fails (gadsd started by hand or by Type=simple).

#include <string>

namespace gads::gadsd {

/// What SdNotify() did.
enum class NotifyResult {
  kNotRequested,  ///< $NOTIFY_SOCKET unset or empty: nothing to do
  kSent,          ///< the datagram was sent
  kFailed,        ///< $NOTIFY_SOCKET set but unusable or the send failed (see error)
};

/// Sends `state` to $NOTIFY_SOCKET as one datagram. On kFailed, `*error`
/// (when given) says why (socket path, errno text). Never throws; safe to
/// call from any thread.
NotifyResult SdNotify(const std::string& state, std::string* error = nullptr);

/// SdNotify to the socket at `socket_path` ("/path" or "@abstract") instead
/// of $NOTIFY_SOCKET (empty: kNotRequested).
NotifyResult SdNotifyTo(const std::string& socket_path, const std::string& state,
                        std::string* error = nullptr);

}  // namespace gads::gadsd
