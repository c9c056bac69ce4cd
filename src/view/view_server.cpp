#include "view/view_server.h"

#include "core/atomic_file.h"
#include "core/error.h"
#include "strokes/texture_table.h"
#include "view/page_files.h"

#include <httplib.h>

#include <condition_variable>
#include <cstdio>
#include <deque>
#include <fstream>
#include <random>
#include <thread>
#include <vector>

namespace isoink {
namespace {

constexpr std::size_t max_body = 2u << 20;
// Enough workers that a browser's idle keep-alive connections (Chromium keeps up to six a host)
// and a slow client or two leave room for the page's requests.
constexpr std::size_t workers = 16, max_queued = 64;

// Worker threads behind a queue of bounded depth: when it is full the accepting thread waits, so
// a flood of connections waits in the kernel's backlog instead of growing a queue.
class BoundedPool : public httplib::TaskQueue {
public:
    BoundedPool() {
        for (std::size_t i = 0; i < workers; ++i) threads_.emplace_back([this] { work(); });
    }
    void enqueue(std::function<void()> fn) override {
        std::unique_lock<std::mutex> lock(mutex_);
        room_.wait(lock, [&] { return jobs_.size() < max_queued || shutdown_; });
        jobs_.push_back(std::move(fn));
        ready_.notify_one();
    }
    void shutdown() override {
        {
            std::lock_guard<std::mutex> lock(mutex_);
            shutdown_ = true;
        }
        ready_.notify_all();
        room_.notify_all();
        for (std::thread& t : threads_) t.join();
    }

private:
    void work() {
        for (;;) {
            std::function<void()> fn;
            {
                std::unique_lock<std::mutex> lock(mutex_);
                ready_.wait(lock, [&] { return !jobs_.empty() || shutdown_; });
                if (jobs_.empty()) return;  // shut down, nothing left
                fn = std::move(jobs_.front());
                jobs_.pop_front();
                room_.notify_one();
            }
            fn();
        }
    }
    std::vector<std::thread> threads_;
    std::deque<std::function<void()>> jobs_;
    std::mutex mutex_;
    std::condition_variable ready_, room_;
    bool shutdown_ = false;
};

bool equal_constant_time(const std::string& a, const std::string& b) {
    if (a.size() != b.size()) return false;
    unsigned char d = 0;
    for (std::size_t i = 0; i < a.size(); ++i) d |= static_cast<unsigned char>(a[i] ^ b[i]);
    return d == 0;
}

bool is_ipv4(const std::string& h) {
    int dots = 0, digits = 0;
    for (char c : h) {
        if (c == '.') {
            if (digits == 0) return false;
            ++dots;
            digits = 0;
        } else if (c >= '0' && c <= '9' && digits < 3) {
            ++digits;
        } else {
            return false;
        }
    }
    return dots == 3 && digits > 0;
}

// A Host header's name may be localhost or an IP literal, never a name a DNS server answers for.
bool allowed_host(const std::string& host, int port) {
    // (Not ":" + to_string: GCC 12 warns falsely of an overlapping copy there.)
    std::string suffix = std::to_string(port);
    suffix.insert(suffix.begin(), ':');
    if (host.size() <= suffix.size() ||
        host.compare(host.size() - suffix.size(), suffix.size(), suffix) != 0)
        return false;
    const std::string name = host.substr(0, host.size() - suffix.size());
    if (name == "localhost" || is_ipv4(name)) return true;
    if (name.size() > 2 && name.front() == '[' && name.back() == ']')
        return name.find_first_not_of("0123456789abcdefABCDEF:.", 1) == name.size() - 1;
    return false;
}

void send_error(httplib::Response& res, int status, const std::string& message) {
    res.status = status;
    res.set_content(json{{"error", message}}.dump(), "application/json");
}

const char* mime_of(const std::string& name) {
    if (name.size() >= 5 && name.compare(name.size() - 5, 5, ".html") == 0)
        return "text/html; charset=utf-8";
    if (name.size() >= 3 && name.compare(name.size() - 3, 3, ".js") == 0)
        return "text/javascript; charset=utf-8";
    if (name.size() >= 4 && name.compare(name.size() - 4, 4, ".css") == 0)
        return "text/css; charset=utf-8";
    return "application/octet-stream";
}

json body_json(const httplib::Request& req) {
    try {
        json j = json::parse(req.body);
        if (!j.is_object()) throw InputError("the request is not a JSON object");
        return j;
    } catch (const json::exception& e) {
        throw InputError(std::string("the request is not JSON: ") + e.what());
    }
}

// A JSON API handler: the body parsed, a refused scene or request a 400 with the parser's
// message, a frame a newer one made stale a 409.
httplib::Server::Handler api(std::function<void(const json&, httplib::Response&)> fn) {
    return [fn = std::move(fn)](const httplib::Request& req, httplib::Response& res) {
        try {
            fn(body_json(req), res);
        } catch (const Cancelled& e) {
            send_error(res, 409, std::string("stale: ") + e.what());
        } catch (const InputError& e) {
            send_error(res, 400, e.what());
        } catch (const UsageError& e) {
            send_error(res, 400, e.what());
        } catch (const json::exception& e) {
            send_error(res, 400, std::string("the request: ") + e.what());
        }
    };
}

}  // namespace

std::string random_token() {
    std::random_device rd;
    char out[33];
    for (int i = 0; i < 4; ++i) std::snprintf(out + 8 * i, 9, "%08x", unsigned(rd()));
    return std::string(out, 32);
}

struct ViewServer::Impl {
    httplib::Server server;
};

ViewServer::ViewServer(ViewSession& session, ViewServerOptions options)
    : impl_(std::make_unique<Impl>()),
      session_(session),
      options_(std::move(options)),
      token_(options_.token.empty() ? random_token() : options_.token) {
    httplib::Server& s = impl_->server;
    s.new_task_queue = [] { return new BoundedPool; };
    s.set_payload_max_length(max_body);
    // Headers and body go out at once: without it Nagle's algorithm and the peer's delayed ACK
    // held every frame back about 40 ms (bench/view_latency.py).
    s.set_tcp_nodelay(true);
    s.set_read_timeout(5, 0);
    s.set_write_timeout(5, 0);
    s.set_keep_alive_max_count(1000);
    s.set_keep_alive_timeout(2);
    s.set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
        res.set_header("Cache-Control", "no-store");
        res.set_header("X-Content-Type-Options", "nosniff");
        res.set_header("Referrer-Policy", "no-referrer");
        if (!allowed_host(req.get_header_value("Host"), port_)) {
            send_error(
                res, 403,
                "Host: expected localhost or an IP address at port " + std::to_string(port_));
            return httplib::Server::HandlerResponse::Handled;
        }
        if (req.has_header("Origin") &&
            req.get_header_value("Origin") != "http://" + req.get_header_value("Host")) {
            send_error(res, 403, "Origin: a request from another site");
            return httplib::Server::HandlerResponse::Handled;
        }
        const std::string token =
            req.has_param("t") ? req.get_param_value("t") : req.get_header_value("X-Isoink-Token");
        if (!equal_constant_time(token, token_)) {
            send_error(res, 403, "the token is missing or wrong: open the URL isoink printed");
            return httplib::Server::HandlerResponse::Handled;
        }
        return httplib::Server::HandlerResponse::Unhandled;
    });
    s.set_exception_handler(
        [](const httplib::Request&, httplib::Response& res, std::exception_ptr ep) {
            try {
                std::rethrow_exception(ep);
            } catch (const std::exception& e) {
                send_error(res, 500, e.what());
            } catch (...) {
                send_error(res, 500, "unknown error");
            }
        });
    const auto page = [this](const std::string& name) {
        return [this, name](const httplib::Request&, httplib::Response& res) {
            for (const EmbeddedFile& f : embedded_files())
                if (f.name == name) {
                    std::string text(f.bytes);
                    // The page's own links carry the token.
                    for (std::size_t at; (at = text.find("{{TOKEN}}")) != std::string::npos;)
                        text.replace(at, 9, token_);
                    res.set_content(text, mime_of(name));
                    res.set_header("Content-Security-Policy",
                                   "default-src 'self'; img-src 'self' blob: data:; "
                                   "style-src 'self'; script-src 'self'; connect-src 'self'");
                    return;
                }
            send_error(res, 404, name + ": not found");
        };
    };
    s.Get("/", page("index.html"));
    s.Get("/view.js", page("view.js"));
    s.Get("/view.css", page("view.css"));
    s.Get("/api/scene", [this](const httplib::Request&, httplib::Response& res) {
        json textures = json::array();
        for (const TextureKind& k : texture_kinds()) textures.push_back(k.name);
        res.set_content(json{{"scene", session_.scene()},
                             {"layers", session_.layers(session_.scene())},
                             {"textures", textures},
                             {"save_to", options_.save_to}}
                            .dump(),
                        "application/json");
    });
    s.Post("/api/layers", api([this](const json& body, httplib::Response& res) {
               res.set_content(
                   json{{"layers", session_.layers(body.value("scene", json()))}}.dump(),
                   "application/json");
           }));
    s.Post("/api/frame", api([this](const json& body, httplib::Response& res) {
               FrameRequest r;
               r.doc = body.value("scene", json());
               r.draft = body.value("draft", false);
               r.client = body.value("client", std::string("page")).substr(0, 64);
               r.format = body.value("format", std::string());
               const Frame f = session_.render(r);
               res.set_header("X-Isoink-Info", f.info.dump());
               res.set_content(f.bytes, f.mime.c_str());
           }));
    s.Post("/api/save", api([this](const json& body, httplib::Response& res) {
               const std::string text = session_.scene_text(body.value("scene", json()));
               if (options_.save_to.empty()) {
                   res.set_header("Content-Disposition", "attachment; filename=\"view.json\"");
                   res.set_content(text, "application/json");
                   return;
               }
               AtomicOutput out(options_.save_to);
               {
                   std::ofstream f(out.temp_path());
                   f << text;
                   if (!f) throw InputError(options_.save_to + ": cannot write the scene");
               }
               out.commit();
               res.set_content(json{{"saved", options_.save_to}}.dump(), "application/json");
           }));
    s.Post("/api/export", api([this](const json& body, httplib::Response& res) {
               const std::string format = body.value("format", std::string("png"));
               const std::string bytes =
                   session_.export_image(body.value("scene", json()), format,
                                         body.value("width", 0), body.value("height", 0));
               res.set_header("Content-Disposition",
                              "attachment; filename=\"view." + format + "\"");
               res.set_content(bytes, format == "png"   ? "image/png"
                                      : format == "svg" ? "image/svg+xml"
                                                        : "application/pdf");
           }));
}

ViewServer::~ViewServer() { stop(); }

void ViewServer::bind() {
    httplib::Server& s = impl_->server;
    if (options_.port == 0) {
        port_ = s.bind_to_any_port(options_.bind);
        if (port_ <= 0) throw InputError("view: cannot listen on " + options_.bind);
    } else {
        if (!s.bind_to_port(options_.bind, options_.port))
            throw InputError("view: cannot listen on " + options_.bind + ":" +
                             std::to_string(options_.port) + " (in use, or not this machine's)");
        port_ = options_.port;
    }
}

std::string ViewServer::url() const {
    const std::string host = options_.bind == "0.0.0.0" || options_.bind == "::" ? "127.0.0.1"
                             : options_.bind.find(':') != std::string::npos
                                 ? "[" + options_.bind + "]"
                                 : options_.bind;
    return "http://" + host + ":" + std::to_string(port_) + "/?t=" + token_;
}

void ViewServer::serve() {
    if (!impl_->server.listen_after_bind() && !stopping_)
        throw InputError("view: cannot serve on " + options_.bind + ":" + std::to_string(port_));
}

void ViewServer::stop() {
    stopping_ = true;
    if (impl_) impl_->server.stop();
}

}  // namespace isoink
