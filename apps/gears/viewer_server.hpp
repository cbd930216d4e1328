/// @file
/// @brief A tiny local HTTP server for the web viewer (`gears view`, `gears render`): serves
/// the built viewer (viewer/dist) and one .glb on 127.0.0.1, GET only, nothing else.
#pragma once

#include <atomic>
#include <map>
#include <string>
#include <thread>

namespace gears::cli {

/// The viewer folder (holding package.json, scripts/ and dist/): $GEARS_VIEWER if set, else
/// the source tree's viewer/ (found beside assets_dir()), else ../share/gears/viewer beside
/// the executable. Throws gears::Error listing what was tried when none has dist/index.html.
std::string find_viewer_dir();

/// Serves `dist_dir`'s files (as they are at construction) under "/" and `glb_path` under
/// "/model.glb", re-reading files on each request so a re-exported file shows on reload.
/// Bounded: requests over 8 KiB, more than 32 open connections or idle clients (10 s) are
/// dropped; any path not in that list is 404, any method but GET is 405.
class ViewerServer {
 public:
  /// Binds 127.0.0.1:`port` (0 = any free port) and listens. Throws gears::Error when the
  /// port is taken or a folder is missing.
  ViewerServer(const std::string& dist_dir, const std::string& glb_path, int port);
  ~ViewerServer();
  ViewerServer(const ViewerServer&) = delete;
  ViewerServer& operator=(const ViewerServer&) = delete;

  int port() const { return m_port; }
  /// The page address that opens the file: http://127.0.0.1:P/?file=/model.glb
  std::string url() const;

  /// Serves until stop() is called or `stop_flag` (if given) becomes true.
  void serve(const std::atomic<bool>* stop_flag = nullptr);
  /// serve() on a background thread.
  void start();
  /// Stops serving and waits for open connections to finish.
  void stop();

 private:
  void handle(int fd);

  std::map<std::string, std::string> m_routes;  ///< URL path → file
  int m_listen_fd = -1;
  int m_port = 0;
  std::atomic<bool> m_stop{false};
  std::atomic<int> m_open{0};
  std::thread m_thread;
};

}  // namespace gears::cli
