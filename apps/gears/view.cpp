/// @file
/// @brief `gears view FILE.glb [--port P]`: serves the web viewer and the file on 127.0.0.1;
/// also the server itself (POSIX sockets, GET only, bounded), which `gears render` reuses.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "commands.hpp"
#include "gears/core/error.hpp"
#include "gears/core/log.hpp"
#include "gears/core/paths.hpp"
#include "gears/io/file_info.hpp"
#include "viewer_server.hpp"

namespace fs = std::filesystem;

namespace gears::cli {

namespace {

constexpr size_t kMaxRequestBytes = 8192;
constexpr int kMaxOpenConnections = 32;
constexpr int kIdleSeconds = 10;

std::string content_type(const std::string& path) {
  static const std::map<std::string, std::string> types = {
      {".html", "text/html; charset=utf-8"},
      {".js", "text/javascript; charset=utf-8"},
      {".css", "text/css; charset=utf-8"},
      {".json", "application/json"},
      {".glb", "model/gltf-binary"},
      {".png", "image/png"},
      {".svg", "image/svg+xml"},
      {".ico", "image/x-icon"},
  };
  const auto it = types.find(fs::path(path).extension().string());
  return it == types.end() ? "application/octet-stream" : it->second;
}

bool send_all(int fd, const char* data, size_t n) {
  while (n > 0) {
    const ssize_t k = ::send(fd, data, n, MSG_NOSIGNAL);
    if (k <= 0) {
      if (k < 0 && errno == EINTR) continue;
      return false;
    }
    data += k;
    n -= static_cast<size_t>(k);
  }
  return true;
}

void respond(int fd, int code, const std::string& reason, const std::string& type,
             const std::string& body) {
  std::ostringstream h;
  h << "HTTP/1.1 " << code << ' ' << reason << "\r\nContent-Type: " << type
    << "\r\nContent-Length: " << body.size()
    << "\r\nCache-Control: no-store\r\nX-Content-Type-Options: nosniff\r\nConnection: "
       "close\r\n\r\n";
  const std::string head = h.str();
  if (send_all(fd, head.data(), head.size())) send_all(fd, body.data(), body.size());
}

std::atomic<bool> g_interrupted{false};
extern "C" void on_signal(int) {
  g_interrupted = true;
}

}  // namespace

std::string find_viewer_dir() {
  std::vector<fs::path> tried;
  if (const char* env = std::getenv("GEARS_VIEWER"); env && *env) tried.emplace_back(env);
  tried.push_back(fs::path(assets_dir()) / ".." / "viewer");
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) tried.push_back(exe.parent_path() / ".." / "share" / "gears" / "viewer");
  std::string list;
  for (const auto& p : tried) {
    if (fs::exists(p / "dist" / "index.html", ec)) return p.lexically_normal().string();
    list += " " + p.lexically_normal().string();
  }
  GEARS_FAIL("the built web viewer (viewer/dist/index.html) was not found in:", list,
             "; run scripts/setup-viewer (npm ci && npm run build in viewer/), or set "
             "GEARS_VIEWER to the viewer folder");
}

ViewerServer::ViewerServer(const std::string& dist_dir, const std::string& glb_path, int port) {
  std::error_code ec;
  GEARS_CHECK(fs::is_directory(dist_dir, ec), "viewer: '", dist_dir, "' is not a folder");
  GEARS_CHECK(fs::is_regular_file(glb_path, ec), "viewer: '", glb_path,
              "' does not exist; write it with `gears export`");
  GEARS_CHECK(port >= 0 && port <= 65535, "viewer: --port must be in 0..65535, got ", port);
  for (const auto& e : fs::recursive_directory_iterator(dist_dir)) {
    if (!e.is_regular_file()) continue;
    const std::string rel = fs::relative(e.path(), dist_dir).generic_string();
    if (rel.front() != '.') m_routes["/" + rel] = e.path().string();
  }
  GEARS_CHECK(m_routes.count("/index.html"), "viewer: ", dist_dir, " has no index.html");
  m_routes["/"] = m_routes["/index.html"];
  m_routes["/model.glb"] = fs::absolute(glb_path).string();

  m_listen_fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  GEARS_CHECK(m_listen_fd >= 0, "viewer: socket() failed: ", std::strerror(errno));
  const int one = 1;
  ::setsockopt(m_listen_fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);  // never reachable from another machine
  addr.sin_port = htons(static_cast<uint16_t>(port));
  if (::bind(m_listen_fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 ||
      ::listen(m_listen_fd, 64) != 0) {
    const std::string why = std::strerror(errno);
    ::close(m_listen_fd);
    GEARS_FAIL("viewer: cannot listen on 127.0.0.1:", port, ": ", why,
               "; choose another --port (0 picks a free one)");
  }
  socklen_t len = sizeof addr;
  ::getsockname(m_listen_fd, reinterpret_cast<sockaddr*>(&addr), &len);
  m_port = ntohs(addr.sin_port);
}

ViewerServer::~ViewerServer() {
  stop();
  if (m_listen_fd >= 0) ::close(m_listen_fd);
}

std::string ViewerServer::url() const {
  return "http://127.0.0.1:" + std::to_string(m_port) + "/?file=/model.glb";
}

void ViewerServer::serve(const std::atomic<bool>* stop_flag) {
  while (!m_stop && !(stop_flag && *stop_flag)) {
    pollfd p{m_listen_fd, POLLIN, 0};
    if (::poll(&p, 1, 200) <= 0) continue;  // wake up regularly to notice a stop request
    const int fd = ::accept4(m_listen_fd, nullptr, nullptr, SOCK_CLOEXEC);
    if (fd < 0) continue;
    if (m_open >= kMaxOpenConnections) {
      ::close(fd);
      continue;
    }
    timeval tv{kIdleSeconds, 0};
    ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    ::setsockopt(fd, SOL_SOCKET, SO_SNDTIMEO, &tv, sizeof tv);
    ++m_open;
    // One short-lived thread per connection: browsers open idle spare connections, which
    // must not hold up the requests that matter.
    std::thread([this, fd] {
      try {
        handle(fd);
      } catch (...) {
      }
      ::close(fd);
      --m_open;
    }).detach();
  }
}

void ViewerServer::start() {
  m_thread = std::thread([this] { serve(); });
}

void ViewerServer::stop() {
  m_stop = true;
  if (m_thread.joinable()) m_thread.join();
  for (int i = 0; i < 200 && m_open > 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
}

void ViewerServer::handle(int fd) {
  std::string req;
  char buf[2048];
  while (req.find("\r\n\r\n") == std::string::npos) {
    if (req.size() > kMaxRequestBytes) return respond(fd, 431, "Too Large", "text/plain", "");
    const ssize_t k = ::recv(fd, buf, sizeof buf, 0);
    if (k <= 0) return;  // closed, idle or error
    req.append(buf, static_cast<size_t>(k));
  }
  std::istringstream line(req.substr(0, req.find("\r\n")));
  std::string method, target, version;
  line >> method >> target >> version;
  if (method != "GET") return respond(fd, 405, "Method Not Allowed", "text/plain", "GET only\n");
  const std::string path = target.substr(0, target.find_first_of("?#"));
  const auto it = m_routes.find(path);
  if (it == m_routes.end()) return respond(fd, 404, "Not Found", "text/plain", "not found\n");
  std::ifstream in(it->second, std::ios::binary);
  if (!in) return respond(fd, 404, "Not Found", "text/plain", "file vanished\n");
  const std::string body((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  respond(fd, 200, "OK", content_type(it->second), body);
}

namespace {

void add_view_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "view", "Serve the web viewer and an exported .glb on 127.0.0.1 and print the address");
  static std::string file;
  static int port = 8765;
  static double seconds = 0;
  cmd->add_option("FILE", file, ".glb written by `gears export`")
      ->required()
      ->check(input_file({".glb"}, "write one with `gears export SEQ.npz -o OUT.glb`"));
  cmd->add_option("--port", port, "port on 127.0.0.1 (0 = any free port)")->capture_default_str();
  cmd->add_option("--seconds", seconds, "stop after this many seconds (0 = until Ctrl-C)")
      ->capture_default_str()
      ->check(non_negative());
  cmd->callback([] {
    // A binary glTF (throws for one that is not); gears' own exports carry its animation.
    if (gears_glb_frames(file) == -1)
      log_warn("view: " + file +
               " was not written by `gears export`; the viewer shows gears' "
               "animations and may show nothing of it");
    ViewerServer server(find_viewer_dir() + "/dist", file, port);
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    std::cout << "gears view: open " << server.url() << "  (Ctrl-C to stop)" << std::endl;
    if (seconds > 0) {
      std::thread([] {
        const auto end = std::chrono::steady_clock::now() +
                         std::chrono::milliseconds(static_cast<long long>(seconds * 1000));
        while (!g_interrupted && std::chrono::steady_clock::now() < end)
          std::this_thread::sleep_for(std::chrono::milliseconds(50));
        g_interrupted = true;
      }).detach();
    }
    server.serve(&g_interrupted);
  });
}

}  // namespace

GEARS_REGISTER_COMMAND("", "view", add_view_command);

}  // namespace gears::cli
