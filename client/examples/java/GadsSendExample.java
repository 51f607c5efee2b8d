// A Java client of gadsd: sends one OVERVIEW depth frame read from a .npy
// file and prints the daemon's plan. Uses the generated gads_lcm.jar and
// Debian's lcm.jar (docs/protocol.md):
//
//   java -cp gads_lcm.jar:/usr/share/java/lcm.jar:gads_examples.jar GadsSendExample \
//     --lcm-url 'udpm://239.255.76.67:7667?ttl=0' --depth depth.npy --intrinsics intr.json
//
// Exit status: 0 when the daemon answered with a planner result (ok,
// no_table, no_objects, no_grasp), 2 when it answered INVALID_FRAME or the
// input was bad, 1 on any other answer or a timeout.

import java.io.IOException;
import java.nio.charset.StandardCharsets;
import java.nio.file.Files;
import java.nio.file.Paths;
import java.util.concurrent.LinkedBlockingQueue;
import java.util.concurrent.TimeUnit;
import java.util.regex.Matcher;
import java.util.regex.Pattern;

import lcm.lcm.LCM;
import lcm.lcm.LCMDataInputStream;
import lcm.lcm.LCMSubscriber;

public class GadsSendExample {
  static String[] STATUS = {"ok", "invalid_frame", "dropped", "no_table", "no_objects",
                            "no_grasp", "internal_error", "shutting_down"};

  // A depth .npy file: row-major float32 metres or uint16, little-endian.
  static class Npy {
    int width, height;
    byte encoding;
    byte[] data;
  }

  static Npy readNpy(String path) throws IOException {
    byte[] b = Files.readAllBytes(Paths.get(path));
    if (b.length < 10 || (b[0] & 0xff) != 0x93 || b[1] != 'N') {
      throw new IOException(path + ": not a .npy file");
    }
    int major = b[6];
    int headerLen, offset;
    if (major == 1) {
      headerLen = (b[8] & 0xff) | ((b[9] & 0xff) << 8);
      offset = 10;
    } else {
      headerLen = (b[8] & 0xff) | ((b[9] & 0xff) << 8) | ((b[10] & 0xff) << 16) | ((b[11] & 0xff) << 24);
      offset = 12;
    }
    String header = new String(b, offset, headerLen, StandardCharsets.ISO_8859_1);
    Matcher descr = Pattern.compile("'descr':\\s*'([<>|=]?)([a-z]\\d+)'").matcher(header);
    Matcher shape = Pattern.compile("'shape':\\s*\\((\\d+),\\s*(\\d+)").matcher(header);
    if (!descr.find() || !shape.find()) throw new IOException(path + ": unsupported .npy header " + header);
    if (header.contains("'fortran_order': True")) throw new IOException(path + ": Fortran order is not supported");
    if (descr.group(1).equals(">")) throw new IOException(path + ": big-endian .npy is not supported");
    Npy npy = new Npy();
    npy.height = Integer.parseInt(shape.group(1));
    npy.width = Integer.parseInt(shape.group(2));
    String type = descr.group(2);
    int bpp;
    if (type.equals("f4")) {
      npy.encoding = gads.depth_frame_t.ENCODING_FLOAT32;
      bpp = 4;
    } else if (type.equals("u2")) {
      npy.encoding = gads.depth_frame_t.ENCODING_UINT16;
      bpp = 2;
    } else {
      throw new IOException(path + ": dtype " + type + " unsupported (use float32 metres or uint16 mm)");
    }
    int start = offset + headerLen;
    int n = npy.width * npy.height * bpp;
    if (b.length - start != n) throw new IOException(path + ": expected " + n + " bytes of pixels");
    npy.data = new byte[n];
    System.arraycopy(b, start, npy.data, 0, n);
    return npy;
  }

  static double number(String json, String key, String path) throws IOException {
    Matcher m = Pattern.compile("\"_?" + key + "\"\\s*:\\s*([-+0-9.eE]+)").matcher(json);
    if (!m.find()) throw new IOException(path + ": no \"" + key + "\"");
    return Double.parseDouble(m.group(1));
  }

  public static void main(String[] args) throws Exception {
    String url = null, depth = null, intrinsics = null, robot = "java-example", prefix = "";
    double timeout = 10.0;
    final String usage = "usage: GadsSendExample [--lcm-url URL] --depth F.npy --intrinsics F.json [--robot R] [--channel-prefix P] [--timeout S]";
    for (String a : args) {
      if (a.equals("--help") || a.equals("-h")) {
        System.out.println(usage);
        System.out.println("Sends one OVERVIEW depth frame to gadsd and prints its plan (docs/protocol.md).");
        System.exit(0);
      }
    }
    if (args.length % 2 != 0) {
      System.err.println("option " + args[args.length - 1] + " needs a value");
      System.exit(2);
    }
    for (int i = 0; i + 1 < args.length; i += 2) {
      switch (args[i]) {
        case "--lcm-url": url = args[i + 1]; break;
        case "--depth": depth = args[i + 1]; break;
        case "--intrinsics": intrinsics = args[i + 1]; break;
        case "--robot": robot = args[i + 1]; break;
        case "--channel-prefix": case "--prefix": prefix = args[i + 1]; break;
        case "--timeout": timeout = Double.parseDouble(args[i + 1]); break;
        default: System.err.println("unknown option " + args[i]); System.exit(2);
      }
    }
    if (depth == null || intrinsics == null) {
      System.err.println(usage);
      System.exit(2);
    }
    Npy npy;
    String intr;
    try {
      npy = readNpy(depth);
      intr = new String(Files.readAllBytes(Paths.get(intrinsics)), StandardCharsets.UTF_8);
    } catch (IOException e) {
      System.err.println("GadsSendExample: " + e.getMessage());
      System.exit(2);
      return;
    }

    gads.depth_frame_t f = new gads.depth_frame_t();
    f.utime = System.currentTimeMillis() * 1000;
    f.request_id = System.nanoTime() & 0x7fffffffffffL;
    f.robot = robot;
    f.camera = "java";
    f.stage = gads.depth_frame_t.STAGE_OVERVIEW;
    f.width = npy.width;
    f.height = npy.height;
    f.fx = number(intr, "fx", intrinsics);
    f.fy = number(intr, "fy", intrinsics);
    f.cx = number(intr, "cx", intrinsics);
    f.cy = number(intr, "cy", intrinsics);
    f.pose_known = false;
    f.X_WC = new gads.pose_t();
    f.X_WC.quaternion_wxyz[0] = 1.0;
    f.encoding = npy.encoding;
    f.depth_scale = 0.001;
    f.byte_order = gads.depth_frame_t.BYTE_ORDER_LITTLE_ENDIAN;
    f.compression = gads.depth_frame_t.COMPRESSION_NONE;
    f.data = npy.data;
    f.data_size = npy.data.length;
    f.method = "";
    f.k = 0;
    f.seed_set = false;
    f.mask_size = 0;  // no target mask (else width x height bytes, non-zero = target)
    f.mask = new byte[0];

    LCM lcm = url == null ? new LCM() : new LCM(url);
    final LinkedBlockingQueue<gads.plan_t> plans = new LinkedBlockingQueue<>();
    final long id = f.request_id;
    final String me = robot;
    lcm.subscribe(prefix + "GADS_PLAN", new LCMSubscriber() {
      public void messageReceived(LCM l, String channel, LCMDataInputStream ins) {
        try {
          gads.plan_t p = new gads.plan_t(ins);
          if (p.request_id == id && p.robot.equals(me)) plans.add(p);
        } catch (IOException e) {
          System.err.println("GadsSendExample: undecodable message on " + channel);
        }
      }
    });
    long t0 = System.nanoTime();
    lcm.publish(prefix + "GADS_DEPTH", f);
    gads.plan_t p = plans.poll((long) (timeout * 1000), TimeUnit.MILLISECONDS);
    double ms = (System.nanoTime() - t0) / 1e6;
    if (p == null) {
      System.err.println("GadsSendExample: no answer within " + timeout + " s");
      System.exit(1);
    }
    String status = p.status >= 0 && p.status < STATUS.length ? STATUS[p.status] : "unknown";
    System.out.printf("plan request_id=%d robot=%s status=%s method=%s round_trip_ms=%.1f daemon=%s%n",
                      p.request_id, p.robot, status, p.method, ms, p.daemon_version);
    if (!p.message.isEmpty()) System.out.println("message: " + p.message);
    System.out.printf("approach theta=%.4f phi=%.4f quality=%.4f%n", p.direction_theta,
                      p.direction_phi, p.direction_quality);
    System.out.printf("viewpoint X_WV position=[%.4f, %.4f, %.4f]%n", p.X_WV.position[0],
                      p.X_WV.position[1], p.X_WV.position[2]);
    if (p.has_grasp) {
      System.out.printf("grasp position=[%.4f, %.4f, %.4f] quaternion_wxyz=[%.4f, %.4f, %.4f, %.4f] width=%.4f quality=%.4f%n",
                        p.grasp.X_WG.position[0], p.grasp.X_WG.position[1], p.grasp.X_WG.position[2],
                        p.grasp.X_WG.quaternion_wxyz[0], p.grasp.X_WG.quaternion_wxyz[1],
                        p.grasp.X_WG.quaternion_wxyz[2], p.grasp.X_WG.quaternion_wxyz[3],
                        p.grasp.width, p.grasp.quality);
    }
    System.out.println("grasps=" + p.num_grasps + " directions=" + p.num_directions);
    lcm.close();
    boolean planner = p.status == gads.plan_t.STATUS_OK || p.status == gads.plan_t.STATUS_NO_TABLE
        || p.status == gads.plan_t.STATUS_NO_OBJECTS || p.status == gads.plan_t.STATUS_NO_GRASP;
    System.exit(planner ? 0 : (p.status == gads.plan_t.STATUS_INVALID_FRAME ? 2 : 1));
  }
}
