// The viewer's HTTP server (http_server.hpp).
#include "http_server.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <fstream>
#include <iterator>
#include <sstream>

namespace frethand::cli {

namespace {

const char* content_type(const std::filesystem::path& file) {
  const std::string ext = file.extension().string();
  if (ext == ".html") return "text/html; charset=utf-8";
  if (ext == ".js") return "text/javascript; charset=utf-8";
  if (ext == ".css") return "text/css; charset=utf-8";
  if (ext == ".json" || ext == ".map") return "application/json";
  if (ext == ".glb") return "model/gltf-binary";
  if (ext == ".gltf") return "model/gltf+json";
  if (ext == ".txt") return "text/plain; charset=utf-8";
  return "application/octet-stream";
}

// Percent-decodes a URL path; nullopt for a broken escape or a NUL byte.
std::optional<std::string> decode_path(const std::string& s) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] != '%') {
      out += s[i];
      continue;
    }
    if (i + 2 >= s.size() || !std::isxdigit(static_cast<unsigned char>(s[i + 1])) ||
        !std::isxdigit(static_cast<unsigned char>(s[i + 2])))
      return std::nullopt;
    out += static_cast<char>(std::stoi(s.substr(i + 1, 2), nullptr, 16));
    i += 2;
  }
  if (out.find('\0') != std::string::npos) return std::nullopt;
  return out;
}

void send_response(int client, int status, const char* type, const std::string& body,
                   bool head_only) {
  const char* reason = status == 200   ? "OK"
                       : status == 400 ? "Bad Request"
                       : status == 404 ? "Not Found"
                       : status == 405 ? "Method Not Allowed"
                                       : "Request Header Fields Too Large";
  std::string out = "HTTP/1.1 " + std::to_string(status) + " " + reason +
                    "\r\nContent-Type: " + type +
                    "\r\nContent-Length: " + std::to_string(body.size()) +
                    "\r\nCache-Control: no-store\r\nConnection: close\r\n";
  if (status == 405) out += "Allow: GET, HEAD\r\n";
  out += "\r\n";
  if (!head_only) out += body;
  send_all(client, out.data(), out.size());
}

void reply(int client, int status, const char* text) {
  send_response(client, status, "text/plain; charset=utf-8", std::string(text) + "\n", false);
}

} // namespace

namespace {
volatile std::sig_atomic_t g_stop = 0;
extern "C" void on_stop_signal(int) { g_stop = 1; }
} // namespace

void stop_on_signals() {
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}
const volatile std::sig_atomic_t& stop_signalled() { return g_stop; }

bool send_all(int client, const char* data, std::size_t size) {
  for (std::size_t sent = 0; sent < size;) {
    const ssize_t n = ::send(client, data + sent, size - sent, MSG_NOSIGNAL);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false; // the client went away
    sent += static_cast<std::size_t>(n);
  }
  return true;
}

StaticServer::~StaticServer() {
  if (fd_ >= 0) ::close(fd_);
}

int StaticServer::listen(int port) {
  fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd_ < 0) return -1;
  const int yes = 1;
  ::setsockopt(fd_, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  if (::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 || ::listen(fd_, 16) != 0) {
    const int e = errno;
    ::close(fd_);
    fd_ = -1;
    errno = e;
    return -1;
  }
  socklen_t len = sizeof addr;
  ::getsockname(fd_, reinterpret_cast<sockaddr*>(&addr), &len);
  return ntohs(addr.sin_port);
}

void StaticServer::serve_once(int timeout_ms) {
  pollfd p{fd_, POLLIN, 0};
  if (::poll(&p, 1, timeout_ms) <= 0) return;
  const int client = ::accept4(fd_, nullptr, nullptr, SOCK_CLOEXEC);
  if (client < 0) return;
  if (!handle(client)) ::close(client);
}

bool StaticServer::handle(int client) {
  // A client that sends nothing, or a byte at a time, must not hold the only thread for long:
  // 5 s per read or write, 10 s for the whole request header.
  timeval timeout{5, 0};
  ::setsockopt(client, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof timeout);
  ::setsockopt(client, SOL_SOCKET, SO_SNDTIMEO, &timeout, sizeof timeout);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  std::string request;
  char buf[2048];
  while (request.find("\r\n\r\n") == std::string::npos) {
    if (request.size() > 16384) return reply(client, 431, "request header too large"), false;
    if (std::chrono::steady_clock::now() > deadline) return false;
    const ssize_t n = ::recv(client, buf, sizeof buf, 0);
    if (n <= 0) return false;
    request.append(buf, static_cast<std::size_t>(n));
  }
  std::istringstream line(request.substr(0, request.find("\r\n")));
  std::string method, target, version;
  line >> method >> target >> version;
  if (version.rfind("HTTP/1.", 0) != 0 || target.empty() || target[0] != '/')
    return reply(client, 400, "bad request"), false;
  if (method != "GET" && method != "HEAD") return reply(client, 405, "only GET and HEAD"), false;
  const std::optional<std::string> path = decode_path(target.substr(0, target.find_first_of("?#")));
  if (!path) return reply(client, 400, "bad path"), false;
  if (const auto route = streams_.find(*path); route != streams_.end() && method == "GET") {
    static const char kHeader[] = "HTTP/1.1 200 OK\r\nContent-Type: text/event-stream\r\n"
                                  "Cache-Control: no-store\r\nConnection: close\r\n\r\n";
    if (!send_all(client, kHeader, sizeof kHeader - 1)) return false;
    route->second(client);
    return true;
  }
  const std::optional<std::filesystem::path> file = resolve(*path);
  if (!file) return reply(client, 404, "not found"), false;
  std::ifstream in(*file, std::ios::binary);
  if (!in) return reply(client, 404, "not found"), false;
  const std::string body((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  send_response(client, 200, content_type(*file), body, method == "HEAD");
  return false;
}

// URL path -> file, only below site_ or data_: no "..", no hidden names, no link leading out.
std::optional<std::filesystem::path> StaticServer::resolve(const std::string& path) const {
  const bool data = path.rfind("/data/", 0) == 0;
  const std::filesystem::path& root = data ? data_ : site_;
  std::filesystem::path file = root;
  const std::string rest = path.substr(data ? 6 : 1);
  std::size_t start = 0;
  while (start <= rest.size()) {
    const std::size_t end = std::min(rest.find('/', start), rest.size());
    const std::string part = rest.substr(start, end - start);
    if (!part.empty()) {
      if (part[0] == '.' || part.find('\\') != std::string::npos) return std::nullopt;
      file /= part;
    }
    start = end + 1;
  }
  std::error_code ec;
  if (std::filesystem::is_directory(file, ec)) file /= "index.html";
  if (!std::filesystem::is_regular_file(file, ec)) return std::nullopt;
  const std::string real = std::filesystem::canonical(file, ec).string();
  const std::string base = std::filesystem::canonical(root, ec).string() + "/";
  if (ec || real.compare(0, base.size(), base) != 0) return std::nullopt;
  return file;
}

} // namespace frethand::cli
