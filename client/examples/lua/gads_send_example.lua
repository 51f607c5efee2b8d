-- A Lua 5.2 client of gadsd: sends one OVERVIEW depth frame read from a .npy
-- file and prints the daemon's plan. Needs Debian's liblcm-lua and the
-- generated gads Lua package on LUA_PATH (installed under
-- share/lua/5.2/gads; docs/protocol.md):
--
--   lua5.2 gads_send_example.lua --lcm-url 'udpm://239.255.76.67:7667?ttl=0' \
--     --depth depth.npy --intrinsics intr.json
--
-- Exit status: 0 for a planner result (ok, no_table, no_objects, no_grasp),
-- 2 for INVALID_FRAME or bad input, 1 for other answers or a timeout.

local STATUS = {[0] = 'ok', 'invalid_frame', 'dropped', 'no_table', 'no_objects',
                'no_grasp', 'internal_error', 'shutting_down'}

local function fail(code, message)
  io.stderr:write('gads_send_example.lua: ' .. message .. '\n')
  os.exit(code)
end

local USAGE = 'usage: gads_send_example.lua [--lcm-url URL] --depth F.npy --intrinsics F.json\n' ..
              '                             [--robot R] [--channel-prefix P] [--timeout S]'

local args = {url = nil, depth = nil, intrinsics = nil, robot = 'lua-example', prefix = '',
              timeout = 10.0}
local i = 1
while i <= #arg do
  local key, value = arg[i], arg[i + 1]
  if key == '--help' or key == '-h' then
    print(USAGE)
    print('Sends one OVERVIEW depth frame to gadsd and prints its plan (docs/protocol.md).')
    os.exit(0)
  end
  if value == nil then fail(2, 'option ' .. key .. ' needs a value') end
  if key == '--lcm-url' then args.url = value
  elseif key == '--depth' then args.depth = value
  elseif key == '--intrinsics' then args.intrinsics = value
  elseif key == '--robot' then args.robot = value
  elseif key == '--channel-prefix' or key == '--prefix' then args.prefix = value
  elseif key == '--timeout' then args.timeout = tonumber(value)
  else fail(2, 'unknown option ' .. key) end
  i = i + 2
end
if not args.depth or not args.intrinsics then fail(2, USAGE) end
if not args.timeout or args.timeout <= 0 then fail(2, '--timeout: expected a number of seconds > 0') end

-- Required after the options, so that --help and bad options work without
-- the LCM runtime or the generated package installed.
local function require_or_fail(name, hint)
  local ok, module = pcall(require, name)
  if not ok then fail(1, "Lua module '" .. name .. "' not found: " .. hint) end
  return module
end
local lcm = require_or_fail('lcm', "install Debian's liblcm-lua (deploy/install-deps.sh)")
local gads = require_or_fail('gads', "put the generated package on LUA_PATH, e.g. " ..
                             "LUA_PATH='/usr/local/share/lua/5.2/?.lua;/usr/local/share/lua/5.2/?/init.lua;;'")

local function read_file(path)
  local f = io.open(path, 'rb')
  if not f then fail(2, path .. ': cannot open') end
  local s = f:read('*a')
  f:close()
  return s
end

-- A depth .npy (float32 metres or uint16, little-endian, C order).
local function read_npy(path)
  local s = read_file(path)
  if s:sub(1, 6) ~= '\147NUMPY' then fail(2, path .. ': not a .npy file') end
  local major = s:byte(7)
  local header_len, offset
  if major == 1 then
    header_len = s:byte(9) + 256 * s:byte(10)
    offset = 10
  else
    header_len = s:byte(9) + 256 * s:byte(10) + 65536 * s:byte(11) + 16777216 * s:byte(12)
    offset = 12
  end
  local header = s:sub(offset + 1, offset + header_len)
  local order, dtype = header:match("'descr':%s*'([<>|=]?)(%a%d+)'")
  local h, w = header:match("'shape':%s*%((%d+),%s*(%d+)")
  if not dtype or not h then fail(2, path .. ': unsupported .npy header') end
  if header:find("'fortran_order': True") then fail(2, path .. ': Fortran order unsupported') end
  if order == '>' then fail(2, path .. ': big-endian .npy unsupported') end
  local encoding, bpp
  if dtype == 'f4' then encoding, bpp = gads.depth_frame_t.ENCODING_FLOAT32, 4
  elseif dtype == 'u2' then encoding, bpp = gads.depth_frame_t.ENCODING_UINT16, 2
  else fail(2, path .. ': dtype ' .. dtype .. ' unsupported (float32 metres or uint16 mm)') end
  w, h = tonumber(w), tonumber(h)
  local start = offset + header_len + 1
  local n = w * h * bpp
  if #s - start + 1 ~= n then fail(2, path .. ': expected ' .. n .. ' bytes of pixels') end
  local bytes = {}
  local k = 1
  for pos = start, start + n - 1, 4096 do
    local chunk = {s:byte(pos, math.min(pos + 4095, start + n - 1))}
    for _, b in ipairs(chunk) do bytes[k] = b; k = k + 1 end
  end
  return {width = w, height = h, encoding = encoding, data = bytes}
end

local function number(json, key, path)
  local v = json:match('"_?' .. key .. '"%s*:%s*([-+%d%.eE]+)')
  if not v then fail(2, path .. ': no "' .. key .. '"') end
  return tonumber(v)
end

local npy = read_npy(args.depth)
local intr = read_file(args.intrinsics)

local f = gads.depth_frame_t:new()
f.utime = math.floor(os.time() * 1e6)
f.request_id = math.floor(os.time() % 100000) * 1000 + math.random(0, 999)
f.robot = args.robot
f.camera = 'lua'
f.stage = gads.depth_frame_t.STAGE_OVERVIEW
f.width, f.height = npy.width, npy.height
f.fx = number(intr, 'fx', args.intrinsics)
f.fy = number(intr, 'fy', args.intrinsics)
f.cx = number(intr, 'cx', args.intrinsics)
f.cy = number(intr, 'cy', args.intrinsics)
f.pose_known = false
f.X_WC = gads.pose_t:new()
f.X_WC.position = {0, 0, 0}
f.X_WC.quaternion_wxyz = {1, 0, 0, 0}
f.encoding = npy.encoding
f.depth_scale = 0.001
f.byte_order = gads.depth_frame_t.BYTE_ORDER_LITTLE_ENDIAN
f.compression = gads.depth_frame_t.COMPRESSION_NONE
f.data = npy.data
f.data_size = #npy.data
f.method = ''
f.k = 0
f.seed_set = false
f.seed = 0
f.mask_size = 0  -- no target mask (else width x height bytes, non-zero = target)
f.mask = {}

local lc = args.url and lcm.lcm.new(args.url) or lcm.lcm.new()
local plan = nil
lc:subscribe(args.prefix .. 'GADS_PLAN', function(channel, data)
  local ok, p = pcall(gads.plan_t.decode, data)
  if ok and p.request_id == f.request_id and p.robot == f.robot then plan = p end
end)
local t0 = os.time()
lc:publish(args.prefix .. 'GADS_DEPTH', f:encode())
local deadline = os.time() + args.timeout
while not plan and os.time() <= deadline do
  lc:timedhandle(0.1)
end
if not plan then fail(1, 'no answer within ' .. args.timeout .. ' s') end

local status = STATUS[plan.status] or 'unknown'
print(string.format('plan request_id=%d robot=%s status=%s method=%s daemon=%s',
                    plan.request_id, plan.robot, status, plan.method, plan.daemon_version))
if plan.message ~= '' then print('message: ' .. plan.message) end
print(string.format('approach theta=%.4f phi=%.4f quality=%.4f', plan.direction_theta,
                    plan.direction_phi, plan.direction_quality))
if plan.has_grasp then
  local p, q = plan.grasp.X_WG.position, plan.grasp.X_WG.quaternion_wxyz
  print(string.format('grasp position=[%.4f, %.4f, %.4f] quaternion_wxyz=[%.4f, %.4f, %.4f, %.4f] width=%.4f quality=%.4f',
                      p[1], p[2], p[3], q[1], q[2], q[3], q[4], plan.grasp.width, plan.grasp.quality))
end
print(string.format('grasps=%d directions=%d', plan.num_grasps, plan.num_directions))
local planner = plan.status == 0 or (plan.status >= 3 and plan.status <= 5)
os.exit(planner and 0 or (plan.status == 1 and 2 or 1))
