// The viewer's web server (cpp-httplib, Debian's libcpp-httplib-dev): one page and a small JSON
// API over HTTP, inside the isoink process. cpp-httplib because it is the smallest well-kept
// server Debian ships for C++ that gives what this needs — a thread pool, body and header limits,
// read and write timeouts, binding port 0 — without an event loop to write (civetweb's C API,
// Boost.Beast's asynchronous one); it has no WebSocket, and frames go as PNG or JPEG responses
// to POSTs (bench/view_latency.py measures both encodings).
//
// Safe by default: it binds 127.0.0.1 unless told otherwise; every request carries the random
// token (query `t` or header X-Isoink-Token, compared in constant time); the Host header must be
// an IP literal or localhost at the server's port (no DNS rebinding) and an Origin, when sent,
// the same host (no cross-site requests); bodies are at most 2 MiB, a connection that stops
// sending or reading is dropped after 5 s (an idle keep-alive one after 2 s), and connections
// queue at most 64 deep behind 16 workers; the scenes it renders may not name files the opened
// scene does not (view/view_session.h).
#pragma once

#include "view/view_session.h"

#include <atomic>
#include <functional>
#include <memory>
#include <string>

namespace isoink {

struct ViewServerOptions {
    std::string bind = "127.0.0.1";
    int port = 0;         // 0: any free port
    std::string save_to;  // "" : the page downloads the saved scene instead
    std::string token;    // "" : a random one
};

class ViewServer {
public:
    ViewServer(ViewSession& session, ViewServerOptions options);
    ~ViewServer();
    ViewServer(const ViewServer&) = delete;
    ViewServer& operator=(const ViewServer&) = delete;

    // Binds (throws InputError naming the address when it cannot).
    void bind();
    int port() const { return port_; }
    const std::string& token() const { return token_; }
    // http://HOST:PORT/?t=TOKEN
    std::string url() const;
    // Serves until stop() (from another thread or a signal handler's thread). Throws InputError
    // when the socket cannot be listened on.
    void serve();
    void stop();

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
    ViewSession& session_;
    ViewServerOptions options_;
    std::string token_;
    int port_ = 0;
    std::atomic<bool> stopping_{false};
};

// A random token: 128 bits from the system's random device, as 32 hex digits.
std::string random_token();

}  // namespace isoink
