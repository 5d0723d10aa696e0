// The HTTP side of the annotator (cpp-httplib): a fixed list of page files, the LSF bundle,
// images confined to --images, the JSON API over the Store, and the checks every request passes
// (token, Host on loopback, JSON content type for writes, body size).
#include <httplib.h>

#include <algorithm>
#include <cctype>
#include <map>

#include "imdial/annotator/annotator.h"
#include "imdial/formats/atomic_file.h"
#include "imdial/formats/input_file.h"
#include "store.h"

namespace imdial::annotator {

namespace fs = std::filesystem;

Status AnnotateOptions::check() const {
  if (dataset.empty()) return make_error("no dataset file", "DATASET");
  if (images_dir.empty()) return make_error("required", "--images");
  if (host.empty()) return make_error("empty", "--host");
  if (port < 0 || port > 65535) return make_error("must be in [0, 65535]", "--port");
  if (!is_loopback_host(host) && token.empty())
    return make_error("binding to '" + host + "' (not loopback) needs --token: anyone on the network could edit the file",
                      "--token");
  for (char c : token)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_' && c != '.' && c != '~')
      return make_error("only letters, digits and - _ . ~ (it goes into a URL and a cookie)", "--token");
  if (max_body_bytes < 1024) return make_error("must be at least 1024", "max_body_bytes");
  if (threads < 1) return make_error("must be at least 1", "threads");
  return {};
}

bool is_loopback_host(const std::string& host) {
  return host == "localhost" || host == "::1" || host == "[::1]" || host.rfind("127.", 0) == 0;
}

namespace {

struct StaticFile {
  std::string content_type;
  std::string bytes;
};

bool same_token(const std::string& a, const std::string& b) {
  // Constant time in the length of the expected token.
  unsigned diff = a.size() != b.size();
  for (std::size_t i = 0; i < b.size(); ++i) diff |= static_cast<unsigned char>(i < a.size() ? a[i] : 0) ^ static_cast<unsigned char>(b[i]);
  return diff == 0;
}

// The host name of a Host header ("127.0.0.1:8080", "[::1]:80", "localhost").
std::string host_name(const std::string& header) {
  if (!header.empty() && header[0] == '[') {
    auto end = header.find(']');
    return end == std::string::npos ? header : header.substr(0, end + 1);
  }
  return header.substr(0, header.find(':'));
}

// The value of cookie `name` in a Cookie header ("a=1; imdial_token=x"), or "".
std::string cookie_value(const std::string& header, const std::string& name) {
  std::size_t pos = 0;
  while (pos < header.size()) {
    while (pos < header.size() && (header[pos] == ' ' || header[pos] == ';')) ++pos;
    std::size_t end = header.find(';', pos);
    if (end == std::string::npos) end = header.size();
    const std::string item = header.substr(pos, end - pos);
    if (item.size() > name.size() && item.compare(0, name.size(), name) == 0 && item[name.size()] == '=')
      return item.substr(name.size() + 1);
    pos = end;
  }
  return {};
}

void json(httplib::Response& res, const Reply& r) {
  res.status = r.status;
  res.set_header("Cache-Control", "no-store");
  res.set_content(r.body, "application/json");
}

void fail(httplib::Response& res, int status, const std::string& message) {
  std::string body = "{\"error\":\"" + message + "\"}";  // messages here are fixed ASCII
  res.status = status;
  res.set_content(body, "application/json");
}

// An image path under the root: every segment a plain name (no "..", ".", empty, backslash or
// NUL), then the resolved path (symlinks followed) must still lie inside the root.
std::optional<fs::path> confined(const fs::path& root, const std::string& relative) {
  if (relative.empty() || relative.size() > 4096) return std::nullopt;
  std::size_t start = 0;
  while (start <= relative.size()) {
    std::size_t end = relative.find('/', start);
    if (end == std::string::npos) end = relative.size();
    const std::string part = relative.substr(start, end - start);
    if (part.empty() || part == "." || part == ".." || part.find('\\') != std::string::npos ||
        part.find('\0') != std::string::npos)
      return std::nullopt;
    start = end + 1;
  }
  std::error_code ec;
  fs::path p = fs::canonical(root / relative, ec);
  if (ec) return std::nullopt;
  fs::path rel = p.lexically_relative(root);
  if (rel.empty() || *rel.begin() == ".." || !fs::is_regular_file(p, ec)) return std::nullopt;
  return p;
}

std::string image_type(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  if (ext == ".png") return "image/png";
  if (ext == ".jpg" || ext == ".jpeg") return "image/jpeg";
  return {};
}

}  // namespace

struct AnnotatorServer::Impl {
  AnnotateOptions options;
  std::unique_ptr<Store> store;
  std::map<std::string, StaticFile> files;  // URL path -> file; nothing else is served
  std::string config;
  httplib::Server http;
  int port = 0;

  Status load_static() {
    struct Want {
      std::string url;
      fs::path file;
      std::string type;
      const char* hint;
    };
    const char* bundle_hint = " (the Label Studio Frontend bundle: build the imdial_annotator_web target, which runs npm ci)";
    const std::vector<Want> want = {
        {"/", options.web_dir / "index.html", "text/html; charset=utf-8", ""},
        {"/annotator.js", options.web_dir / "annotator.js", "application/javascript; charset=utf-8", ""},
        {"/annotator.css", options.web_dir / "annotator.css", "text/css; charset=utf-8", ""},
        {"/lsf/main.js", options.lsf_dir / "js" / "main.js", "application/javascript; charset=utf-8", bundle_hint},
        {"/lsf/main.css", options.lsf_dir / "css" / "main.css", "text/css; charset=utf-8", bundle_hint},
    };
    for (const auto& w : want) {
      auto bytes = read_input(w.file, "a file of the annotator's page");
      if (!bytes) {
        Error e = bytes.error();
        e.message += w.hint;
        return e;
      }
      files[w.url] = {w.type, std::move(*bytes)};
    }
    auto xml = read_input(options.config_file, "a Label Studio config (XML)", false);
    if (!xml) return xml.error();
    config = std::move(*xml);
    return {};
  }

  bool allowed(const httplib::Request& req, httplib::Response& res) {
    if (!options.token.empty()) {
      std::string given = req.get_header_value("X-Imdial-Token");
      const bool by_query = given.empty() && req.has_param("token");
      if (by_query) given = req.get_param_value("token");
      if (given.empty()) given = cookie_value(req.get_header_value("Cookie"), "imdial_token");
      if (!same_token(given, options.token)) {
        fail(res, 401, "missing or wrong token (open the URL the annotator printed)");
        return false;
      }
      // The printed URL carries the token once; the page's script, style and image requests then
      // carry it as a same-site cookie.
      if (by_query) res.set_header("Set-Cookie", "imdial_token=" + given + "; Path=/; HttpOnly; SameSite=Strict");
    } else if (!is_loopback_host(host_name(req.get_header_value("Host")))) {
      // Loopback without a token: a page on another origin reaching us through DNS rebinding
      // would send its own host name.
      fail(res, 403, "Host is not a loopback name");
      return false;
    }
    if (req.method == "POST") {
      const std::string type = req.get_header_value("Content-Type");
      if (type.rfind("application/json", 0) != 0) {
        // Cross-site forms cannot send application/json without a preflight we never answer.
        fail(res, 415, "POST bodies must be application/json");
        return false;
      }
    }
    return true;
  }

  void routes() {
    http.set_payload_max_length(options.max_body_bytes);
    http.set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
      res.set_header("X-Content-Type-Options", "nosniff");
      res.set_header("Referrer-Policy", "no-referrer");
      return allowed(req, res) ? httplib::Server::HandlerResponse::Unhandled : httplib::Server::HandlerResponse::Handled;
    });
    for (const auto& [url, file] : files) {
      http.Get(url, [this, url = url](const httplib::Request&, httplib::Response& res) {
        const StaticFile& f = files.at(url);
        res.set_content(f.bytes, f.content_type);
      });
    }
    http.Get("/api/config", [this](const httplib::Request&, httplib::Response& res) {
      res.set_content(config, "application/xml; charset=utf-8");
    });
    http.Get("/api/dataset", [this](const httplib::Request&, httplib::Response& res) { json(res, store->list()); });
    http.Get(R"(/api/records/(\d{1,9}))", [this](const httplib::Request& req, httplib::Response& res) {
      json(res, store->get(std::stoul(req.matches[1])));
    });
    http.Post(R"(/api/records/(\d{1,9}))", [this](const httplib::Request& req, httplib::Response& res) {
      json(res, store->save(std::stoul(req.matches[1]), req.body));
    });
    http.Get(R"(/img/(.+))", [this](const httplib::Request& req, httplib::Response& res) {
      auto p = confined(store->images_root(), req.matches[1]);
      const std::string type = p ? image_type(*p) : std::string();
      if (!p || type.empty()) return fail(res, 404, "no such image");
      auto bytes = read_input(*p, "an image file");
      if (!bytes) return fail(res, 404, "no such image");
      res.set_content(std::move(*bytes), type);
    });
  }
};

AnnotatorServer::AnnotatorServer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
AnnotatorServer::~AnnotatorServer() { stop(); }

Result<std::unique_ptr<AnnotatorServer>> AnnotatorServer::create(const AnnotateOptions& options) {
  if (auto s = options.check(); !s) return s.error();
  auto impl = std::make_unique<Impl>();
  impl->options = options;
  if (auto s = impl->load_static(); !s) return s.error();
  auto store = Store::open(options.dataset, options.images_dir, options.data_dir, options.roots);
  if (!store) return store.error();
  impl->store = std::move(*store);
  impl->routes();
  const int threads = options.threads;
  impl->http.new_task_queue = [threads] { return new httplib::ThreadPool(static_cast<std::size_t>(threads)); };
  if (options.port == 0) {
    impl->port = impl->http.bind_to_any_port(options.host);
  } else {
    impl->port = impl->http.bind_to_port(options.host, options.port) ? options.port : -1;
  }
  if (impl->port <= 0)
    return make_error("cannot listen on " + options.host + ":" + std::to_string(options.port) + " (in use?)", "--port");
  return std::unique_ptr<AnnotatorServer>(new AnnotatorServer(std::move(impl)));
}

int AnnotatorServer::port() const { return impl_->port; }

std::string AnnotatorServer::url() const {
  const std::string& h = impl_->options.host;
  std::string host = h.find(':') != std::string::npos && h[0] != '[' ? "[" + h + "]" : h;
  std::string u = "http://" + host + ":" + std::to_string(impl_->port) + "/";
  if (!impl_->options.token.empty()) u += "?token=" + impl_->options.token;
  return u;
}

Status AnnotatorServer::run() {
  if (!impl_->http.listen_after_bind()) return make_error("the HTTP server stopped with an error", "--port");
  return {};
}

void AnnotatorServer::stop() {
  if (impl_) impl_->http.stop();
}

std::size_t AnnotatorServer::saves() const { return impl_->store->saves(); }

Status annotate(const AnnotateOptions& options, const std::function<void(const std::string& url)>& ready) {
  auto server = AnnotatorServer::create(options);
  if (!server) return server.error();
  if (ready) ready((*server)->url());
  return (*server)->run();
}

}  // namespace imdial::annotator
