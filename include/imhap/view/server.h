// The web app's server (`imhap serve`, docs/web.md): the page in web/ and a JSON API over the
// library under /api/.
//
//   GET  /api/motions               the motions' parameter schema (as `imhap motions --json`)
//   GET  /api/bodies                the body presets (as `imhap bodies --json`)
//   POST /api/generate              {motion, parameters, body, fps} or {sequence: [...], ...} -> frames
//   POST /api/plan                  a scene file's JSON -> the planned clip's frames, the plan, the scene
//   POST /api/export?format=F       a generate or {"scene": ...} request -> the file (bvh, glb, gltf, json ...)
//   GET  /, /index.html, /src/*, /css/*   the page (from the web folder)
//   GET  /vendor/three/build/*, /vendor/three/examples/jsm/*   three.js (web/node_modules/three)
//
// Errors are 4xx with a JSON body {"error": message, "field": "..."}: the library's own message
// and the request field it is about ("parameters.chair_height", "sequence[2].motion", "body"),
// so that a page can show it next to the field. Nothing outside the web folder is ever served.
//
// Every request is held to the budgets of ServeOptions (body bytes, frames, obstacles, planning
// time); over one it gets a 4xx naming the budget's option.
//
// Two layers: WebApp answers one request without sockets (tests, benchmarks); WebServer and
// Serve put it behind cpp-httplib on a socket, with connections of their own: one poll thread
// holds every connection until a whole request head is there (slow and idle clients hold no
// worker), and a request is served only for this server's Host, a POST only from its own page
// as application/json (docs/web.md, "Security").
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "imhap/core/expected.h"

namespace imhap {

// The budgets every request is held to (docs/web.md, "Budgets"): over one, a request gets a 4xx
// naming the limit before the work is done.
struct ServeOptions {
  std::string host = "127.0.0.1";     // the address to bind; loopback unless told otherwise
  int port = 8080;                    // 0: any free port (WebServer::port() tells which)
  std::string web_dir;                // the page's folder; empty: DefaultWebDir()
  // request bodies: larger ones get 413, counted as they stream in (Content-Length, chunked, and
  // after inflating gzip/deflate/br), so no more than this is ever buffered
  std::size_t max_body_bytes = 1u << 20;
  // frames one /api/generate, /api/export or /api/plan answer may hold (422 beyond): bounds the
  // memory (~2 kB a frame in the clip, ~0.6 kB in the answer) and the time (~1 us a frame)
  std::int64_t max_frames = 20000;
  // obstacles one scene may have (422 beyond)
  std::size_t max_obstacles = 5000;
  // a plan that has not finished after this long gets 422 (it finishes on its own thread and is
  // dropped); at most max_plans_running such threads at once (429 beyond)
  double plan_deadline_seconds = 0.8;
  int max_plans_running = 2;
  // the socket layer: a request's head (and a Content-Length body) must arrive within
  // request_timeout_seconds of its first byte; a connection without a request is closed after
  // idle_timeout_seconds; slow or idle connections wait in one poll thread and never hold a
  // worker; each read or write of a worker waits at most io_timeout_seconds
  double request_timeout_seconds = 10.0;
  double idle_timeout_seconds = 5.0;
  double io_timeout_seconds = 5.0;
  int max_connections = 512;  // open connections; beyond, the oldest idle one is closed
  // answers over 1.4 kB of text or JSON are gzipped (zlib's fastest level) for clients that accept
  // it on other machines; on this one the transfer costs less than the compression (the Fig. 15
  // answer: 2.5 ms as it is, ~10 ms gzipped), unless this is set (tests)
  bool gzip_loopback = false;
};

// The web folder of the source tree this library was built from (IMHAP_WEB_DIR).
std::string DefaultWebDir();

// The motions and their parameters as `imhap motions --json` lists them: an array of {name,
// summary, keyframes, parameters: [{name, type, unit, default, min, max | choices, description}]},
// dumped with `indent` (-1: compact).
std::string MotionsSchemaJson(int indent = -1);

// The body presets as `imhap bodies --json` lists them: [{name, stature, mass, mass_table,
// description}].
std::string BodiesSchemaJson(int indent = -1);

// One HTTP request, as the socket layer hands it over.
struct WebRequest {
  std::string method;  // "GET", "POST", ...
  std::string path;    // percent-decoded, without the query
  std::vector<std::pair<std::string, std::string>> query;  // decoded query parameters
  std::string body;
};

struct WebResponse {
  int status = 200;
  std::string content_type;
  std::string body;
  std::vector<std::pair<std::string, std::string>> headers;  // extra headers (Allow, Content-Disposition)
};

// The app: routes a request to the API or to a static file. Thread-safe (Handle is const and
// keeps no state between requests); never throws.
class WebApp {
 public:
  explicit WebApp(ServeOptions options = {});
  WebResponse Handle(const WebRequest& request) const;
  const ServeOptions& options() const { return options_; }

 private:
  ServeOptions options_;
  std::string web_root_;    // canonical web folder
  std::string motions_json_;
  std::string bodies_json_;
  std::shared_ptr<std::atomic<int>> plans_running_;  // plans on their own threads (deadline)
};

// WebApp on a socket (cpp-httplib). Bind, then Run on some thread until Stop.
class WebServer {
 public:
  explicit WebServer(ServeOptions options = {});
  ~WebServer();
  WebServer(const WebServer&) = delete;
  WebServer& operator=(const WebServer&) = delete;

  // Binds options.host:options.port (port 0: a free port). Fails naming the address and why
  // ("address in use" when another process listens there).
  Status Bind();
  int port() const;
  // "http://127.0.0.1:8080/" once bound
  std::string url() const;
  // Serves until Stop(); returns at once when not bound.
  void Run();
  // Stops a Run() on another thread (safe to call from any thread, more than once).
  void Stop();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Binds, calls on_ready(url) and serves until the process ends (blocking). Fails when the
// address cannot be bound or the web folder has no index.html.
Status Serve(const ServeOptions& options, const std::function<void(const std::string& url)>& on_ready);

}  // namespace imhap
