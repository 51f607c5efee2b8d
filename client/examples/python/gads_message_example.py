#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
"""Encodes a gads depth frame into LCM bytes and decodes it back with the
generated Python bindings (package `gads`, installed on Debian's python3 path
by `cmake --install`; docs/protocol.md, "Python").

Debian ships no Python LCM runtime, so the bindings encode and decode only:
publish the bytes with any LCM transport (e.g. a pip-installed `lcm`:
lcm.LCM(url).publish("GADS_DEPTH", data)) and decode the answers of
GADS_PLAN with gads.plan_t.decode(data).

Usage: python3 gads_message_example.py [--out frame.bin]
Exits 0 and prints "round trip ok ..." when every field survived the round
trip; 1 otherwise."""
import argparse
import struct
import sys

import gads


def make_frame(width, height):
    """A float32 depth frame of a tilted plane 0.5 .. 0.6 m away."""
    f = gads.depth_frame_t()
    f.utime = 1700000000000000
    f.request_id = 7
    f.robot = "arm1"
    f.camera = "python-example"
    f.stage = gads.depth_frame_t.STAGE_OVERVIEW
    f.width, f.height = width, height
    f.fx, f.fy, f.cx, f.cy = 80.0, 80.0, (width - 1) / 2.0, (height - 1) / 2.0
    f.pose_known = True
    f.X_WC.position = [0.0, 0.0, 0.65]
    f.X_WC.quaternion_wxyz = [0.0, 1.0, 0.0, 0.0]  # looking straight down
    f.encoding = gads.depth_frame_t.ENCODING_FLOAT32
    f.depth_scale = 1.0
    f.byte_order = gads.depth_frame_t.BYTE_ORDER_LITTLE_ENDIAN
    f.compression = gads.depth_frame_t.COMPRESSION_NONE
    depths = [0.5 + 0.1 * u / (width - 1) for v in range(height) for u in range(width)]
    f.data = struct.pack("<%df" % len(depths), *depths)
    f.data_size = len(f.data)
    f.method = "gads"
    f.k = 5
    f.seed_set = True
    f.seed = 3
    f.mask_size = 0  # no target mask: every object
    f.mask = b""
    return f


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", help="also write the encoded frame to this file")
    args = parser.parse_args()

    frame = make_frame(8, 6)
    data = frame.encode()
    back = gads.depth_frame_t.decode(data)
    fields = [s for s in gads.depth_frame_t.__slots__ if s != "X_WC"]
    changed = [s for s in fields if getattr(back, s) != getattr(frame, s)]
    if list(back.X_WC.position) != list(frame.X_WC.position) or \
            list(back.X_WC.quaternion_wxyz) != list(frame.X_WC.quaternion_wxyz):
        changed.append("X_WC")
    if changed:
        print("round trip changed: " + ", ".join(changed), file=sys.stderr)
        return 1
    # The bytes carry the type's fingerprint: another type refuses them.
    try:
        gads.plan_t.decode(data)
        print("plan_t.decode accepted a depth_frame_t", file=sys.stderr)
        return 1
    except ValueError:
        pass
    if args.out:
        with open(args.out, "wb") as out:
            out.write(data)
    depths = struct.unpack("<%df" % (back.width * back.height), back.data)
    print("round trip ok: depth_frame_t %dx%d, %d bytes, depth %.3f .. %.3f m, from %s"
          % (back.width, back.height, len(data), min(depths), max(depths), gads.__file__))
    return 0


if __name__ == "__main__":
    sys.exit(main())
