// ik6r-server: the page, the REST API and the WebSocket on one port, and the only path by
// which anything reaches the motors (docs/architecture.md, the data path).
#include <chrono>
#include <climits>
#include <condition_variable>
#include <mutex>
#include <thread>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <unistd.h>

#include <boost/program_options.hpp>

#include "ik6r/arm_description.hpp"
#include "ik6r/urdf/urdf_arm.hpp"
#include "ik6r/server/child_process.hpp"
#include "ik6r/server/server.hpp"
#include "ik6r/motion/supervisor.hpp"

#ifdef IK6R_HAVE_SERIAL
#include "ik6r/dxl/arm_driver.hpp"
#endif

namespace po = boost::program_options;
using namespace ik6r;

namespace {

#ifdef IK6R_HAVE_SERIAL
std::filesystem::path selfDirectory() {
  char buf[PATH_MAX];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) return {};
  buf[n] = '\0';
  return std::filesystem::path(buf).parent_path();
}
#endif

#ifdef IK6R_HAVE_SERIAL
// Retries ArmDriver::start() once a second until it succeeds or the server stops.
class DriverStarter {
 public:
  explicit DriverStarter(dxl::ArmDriver& driver)
      : thread_([this, &driver] {
          std::string last;
          std::unique_lock lock(mutex_);
          while (!wake_.wait_for(lock, std::chrono::seconds(1), [this] { return stopping_; })) {
            lock.unlock();
            const dxl::PortStatus started = driver.start();
            lock.lock();
            if (started.ok()) {
              std::cerr << "ik6r-server: serial link started\n";
              return;
            }
            if (started.message != last) std::cerr << "ik6r-server: serial: " << started.message << " (retrying)\n";
            last = started.message;
          }
        }) {}
  ~DriverStarter() {
    {
      std::lock_guard lock(mutex_);
      stopping_ = true;
    }
    wake_.notify_all();
    thread_.join();
  }

 private:
  std::mutex mutex_;
  std::condition_variable wake_;
  bool stopping_ = false;
  std::thread thread_;
};
#endif

std::string generateToken() {
  std::random_device rd;
  static const char* const digits = "0123456789abcdef";
  std::string t;
  for (int i = 0; i < 32; ++i) t.push_back(digits[rd() & 15u]);
  return t;
}

std::string serialKind(const std::string& serial) {
  if (serial == "none") return "none";
  if (serial == "mock") return "mock";
  if (serial.rfind("tcp://", 0) == 0) return "tcp";
  return "tty";
}

}  // namespace

namespace {
// "0.15", not "0.14999999999999999", in --help.
std::string shortest(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}
}  // namespace

// Without --web-root: the page installed with this binary (<prefix>/share/ik6r/web, found from
// <prefix>/bin where the binary runs), else the source tree's web/ it was built from
// (IK6R_SOURCE_WEB_ROOT, set in backend/CMakeLists.txt). Empty when neither holds index.html.
static std::string defaultWebRoot(const char*& which) {
  std::error_code ec;
  const auto self = std::filesystem::read_symlink("/proc/self/exe", ec);
  const auto installed = self.parent_path() / ".." / "share" / "ik6r" / "web";
  if (!ec && std::filesystem::is_regular_file(installed / "index.html", ec)) {
    which = "installed with it";
    return std::filesystem::weakly_canonical(installed, ec).string();
  }
#ifdef IK6R_SOURCE_WEB_ROOT
  if (std::filesystem::is_regular_file(std::filesystem::path(IK6R_SOURCE_WEB_ROOT) / "index.html", ec)) {
    which = "the source tree it was built from";
    return IK6R_SOURCE_WEB_ROOT;
  }
#endif
  return {};
}

int main(int argc, char** argv) {
  server::ServerConfig config;
  server::SupervisorConfig supervision;
  std::string serial = "mock", arm_name = "paper", mockboard, mock_record, mock_control;
  std::vector<std::string> mock_args;
  int baud = 1000000;
  int read_timeout_s = 10;
  int ws_idle_timeout_s = 10;
  double cycle_hz = 100.0;

  po::options_description opts("ik6r-server options");
  opts.add_options()
      ("help,h", "show this help")
      ("bind", po::value(&config.bind)->default_value(config.bind), "address to listen on (anything but loopback needs a token)")
      ("port", po::value(&config.port)->default_value(config.port), "TCP port; 0 picks a free one (printed on the first line)")
      ("serial", po::value(&serial)->default_value(serial), "mock | none | /dev/ttyACM0 | tcp://host:port")
      ("baud", po::value(&baud)->default_value(baud), "serial baud rate (tty only)")
      ("arm", po::value(&arm_name)->default_value(arm_name), "arm description: a preset (paper, kuka-kr6-r700, abb-irb2400), an arm JSON file or a .urdf (root link to tool0)")
      ("web-root", po::value(&config.web_root), "directory of the page (index.html at /)")
      ("mesh-root", po::value(&config.mesh_root), "directory of the meshes a URDF --arm names (package://P/X is DIR/P/X), served at /meshes/")
      ("token", po::value(&config.token), "access token (generated and printed when binding off loopback)")
      ("allow-origin", po::value(&config.allowed_origins)->composing(), "extra browser Origin allowed (repeatable)")
      ("state-rate", po::value(&config.state_rate_hz)->default_value(config.state_rate_hz, shortest(config.state_rate_hz)), "state messages per second")
      ("control-rate", po::value(&cycle_hz)->default_value(cycle_hz), "supervisor and driver cycles per second")
      ("stale-timeout", po::value(&supervision.stale_timeout_s)->default_value(supervision.stale_timeout_s, shortest(supervision.stale_timeout_s)), "s without a streamed target before the arm holds")
      ("tcp-speed", po::value(&supervision.tcp_speed_max)->default_value(supervision.tcp_speed_max, shortest(supervision.tcp_speed_max)), "m/s TCP speed cap")
      ("jump-threshold", po::value(&supervision.jump_threshold_rad)->default_value(supervision.jump_threshold_rad, shortest(supervision.jump_threshold_rad)), "rad: a streamed target step above this is refused")
      ("require-deadman", po::bool_switch(&supervision.require_deadman), "live WebSocket targets move the arm only while the client holds its dead-man enable")
      ("max-connections", po::value(&config.max_connections)->default_value(config.max_connections), "connections in all (then reserved slots for e-stop and control)")
      ("max-connections-per-address", po::value(&config.max_connections_per_address)->default_value(config.max_connections_per_address), "connections from one address")
      ("io-threads", po::value(&config.io_threads)->default_value(config.io_threads), "network threads")
      ("read-timeout", po::value(&read_timeout_s)->default_value(read_timeout_s), "s allowed for one HTTP request (header and body) or one response write")
      ("ws-idle-timeout", po::value(&ws_idle_timeout_s)->default_value(ws_idle_timeout_s), "s without a frame from a WebSocket client before it is closed (pinged at half of it)")
      ("mockboard", po::value(&mockboard), "path of ik6r-mockboard for --serial mock (default: next to this build, then $PATH)")
      ("mock-record", po::value(&mock_record), "--serial mock: the mock board records every instruction packet to this file")
      ("mock-control", po::value(&mock_control), "--serial mock: the mock board's fault-injection socket")
      ("mock-arg", po::value(&mock_args)->composing(), "--serial mock: extra argument for the mock board (repeatable)");

  po::variables_map vm;
  try {
    po::store(po::parse_command_line(argc, argv, opts), vm);
    po::notify(vm);
  } catch (const std::exception& e) {
    std::cerr << "ik6r-server: " << e.what() << "\n" << opts << "\n";
    return 2;
  }
  if (vm.count("help")) {
    std::cout << opts << "\n";
    return 0;
  }
  if (!(config.state_rate_hz >= 1 && config.state_rate_hz <= 1000) || !(cycle_hz >= 10 && cycle_hz <= 1000) ||
      !(supervision.stale_timeout_s >= 0.02 && supervision.stale_timeout_s <= 5) ||
      !(supervision.tcp_speed_max > 0 && supervision.tcp_speed_max <= 2) ||
      !(supervision.jump_threshold_rad > 0 && supervision.jump_threshold_rad <= 3.2) ||
      config.io_threads < 1 || config.io_threads > 64 || read_timeout_s < 1 || read_timeout_s > 300 ||
      ws_idle_timeout_s < 1 || ws_idle_timeout_s > 300 || config.max_connections < 1 || config.max_connections > 100000 ||
      config.max_connections_per_address < 1) {
    std::cerr << "ik6r-server: a rate, timeout, speed or thread count is out of range (see --help)\n";
    return 2;
  }
  supervision.control_hz = cycle_hz;
  config.log = [](const std::string& line) { std::cerr << "ik6r-server: " << line << std::endl; };
  config.read_timeout = std::chrono::seconds(read_timeout_s);
  config.ws_idle_timeout = std::chrono::seconds(ws_idle_timeout_s);

  ArmDescription arm;
  try {
    urdf::RobotModel model = urdf::loadRobotModel(arm_name);
    arm = std::move(model.arm);
    std::vector<std::string> skipped;
    config.meshes = urdf::servedMeshes(model.meshes, config.mesh_root, skipped);
    for (const auto& s : skipped) std::cerr << "ik6r-server: mesh not drawn: " << s << "\n";
    if (!config.meshes.empty()) std::cerr << "ik6r-server: " << config.meshes.size() << " meshes from " << config.mesh_root << "\n";
  } catch (const std::exception& e) {
    std::cerr << "ik6r-server: --arm " << arm_name << ": " << e.what() << "\n";
    return 2;
  }
  if (!vm.count("web-root")) {
    const char* which = "";
    config.web_root = defaultWebRoot(which);
    if (config.web_root.empty())
      std::cerr << "ik6r-server: no page found (give --web-root DIR); serving the API only\n";
    else
      std::cerr << "ik6r-server: page from " << config.web_root << " (" << which << "; --web-root overrides)\n";
  }
  if (!config.web_root.empty() && !std::filesystem::is_directory(config.web_root)) {
    std::cerr << "ik6r-server: --web-root " << config.web_root << " is not a directory\n";
    return 2;
  }
  bool generated_token = false;
  if (!server::isLoopback(config.bind) && config.token.empty()) {
    config.token = generateToken();
    generated_token = true;
  }

  // The mock board's --link lives here: reconnects go through a name only this server uses,
  // never a /dev/pts/N that another process may get after an unplug. Outlives mock_process.
  std::optional<server::PrivateDir> mock_dir;
  server::ChildProcess mock_process;
  std::string port = serial;
#ifdef IK6R_HAVE_SERIAL
  std::unique_ptr<dxl::ArmDriver> driver;
  std::optional<DriverStarter> starter;
  if (serial == "mock") {
    const auto dir = selfDirectory();
    const std::string exe = server::findExecutable(
        "ik6r-mockboard", mockboard,
        {(dir / "ik6r-mockboard").string(), (dir / "../serial/ik6r-mockboard").string(),
#ifdef IK6R_MOCKBOARD_BUILD_PATH
         IK6R_MOCKBOARD_BUILD_PATH
#endif
        });
    if (exe.empty()) {
      std::cerr << "ik6r-server: ik6r-mockboard not found (give --mockboard PATH)\n";
      return 1;
    }
    try {
      mock_dir.emplace("ik6r-server-");
    } catch (const std::exception& e) {
      std::cerr << "ik6r-server: mock board: " << e.what() << "\n";
      return 1;
    }
    const std::string link = mock_dir->path() + "/bus";
    // The mock board models the arm the server loaded, whatever form --arm came in (a URDF
    // too): it gets it as an arm JSON file.
    const std::string arm_file = mock_dir->path() + "/arm.json";
    if (!(std::ofstream(arm_file) << toJson(arm) << "\n")) {
      std::cerr << "ik6r-server: mock board: cannot write " << arm_file << "\n";
      return 1;
    }
    std::vector<std::string> args{exe, "--pty", "--link", link, "--arm", arm_file};
    if (!mock_record.empty()) args.insert(args.end(), {"--record", mock_record});
    if (!mock_control.empty()) args.insert(args.end(), {"--control", mock_control});
    args.insert(args.end(), mock_args.begin(), mock_args.end());
    std::string slave;
    try {
      mock_process = server::ChildProcess::start(args, std::chrono::seconds(20), slave);
    } catch (const std::exception& e) {
      std::cerr << "ik6r-server: mock board: " << e.what() << "\n";
      return 1;
    }
    port = link;
    std::cerr << "ik6r-server: mock board on " << slave << ", reached through " << link << "\n";
  }
  if (serial != "none") {
    dxl::DriverConfig dc;
    dc.port = port;
    dc.baud = baud;
    dc.cycle_hz = cycle_hz;
    dc.arm = arm;
    if (serial == "mock") {
      // The simulated board shares the CPU with everything else on the machine: a stall of the
      // scheduler is not a broken cable, so give it more time before calling the link lost.
      dc.reply_margin_s = 0.1;
      dc.lost_after_failed_cycles = 5;
    }
    driver = dxl::makeArmDriver(dc);
    if (const dxl::PortStatus started = driver->start(); !started.ok()) {
      // Not fatal: the page still works, the state says why the arm cannot be armed, and the
      // start is retried (a board plugged in later, a mock board not answering yet).
      std::cerr << "ik6r-server: serial " << port << ": " << started.message << " (retrying every second)\n";
      starter.emplace(*driver);
    }
  }
  dxl::ArmDriver* driver_ptr = driver.get();
#else
  if (serial != "none") {
    std::cerr << "ik6r-server: built without the serial bridge (IK6R_BUILD_SERIAL=OFF): only --serial none\n";
    return 2;
  }
  motion::ArmPort* driver_ptr = nullptr;
#endif
  config.serial_port = port;
  config.serial_kind = serialKind(serial);

  server::Supervisor supervisor(arm, driver_ptr, supervision);
  std::optional<server::ControlLoop> loop;
  loop.emplace(supervisor);
  int rc = 0;
  try {
    server::Server srv(config, arm, supervisor);
    srv.listen();
    const std::string host = config.bind.find(':') != std::string::npos ? "[" + config.bind + "]" : config.bind;
    std::printf("listening on http://%s:%u\n", host.c_str(), static_cast<unsigned>(srv.port()));
    if (!config.token.empty())
      std::printf("token: %s%s\n", generated_token ? config.token.c_str() : "(given with --token)",
                  generated_token ? " (open http://HOST:PORT/?token=... once; it is kept in a cookie)" : "");
    std::fflush(stdout);
    srv.run(true);
    std::cerr << "ik6r-server: stopped\n";
  } catch (const std::exception& e) {
    std::cerr << "ik6r-server: " << e.what() << "\n";
    rc = 1;
  }
  loop.reset();
#ifdef IK6R_HAVE_SERIAL
  starter.reset();
  if (driver) driver->stop();
#endif
  mock_process.terminate();
  return rc;
}
