// The task service over HTTP/JSON (`comutar dispatcher --http PORT`), on cpp-httplib (Debian's
// libcpp-httplib-dev): the same Dispatcher::handle as the DDS topics, documented by
// docs/schemas/tasks.openapi.json.
//   POST   /api/tasks       a scenario's task entry {"id"?, "kind", "at"?, "params"?}
//                           201 {"id"} stored; 400 {"error"} with the JSON path, nothing stored
//   GET    /api/tasks       200 [task, ...]
//   GET    /api/tasks/{id}  200 task with its history; 404
//   DELETE /api/tasks/{id}  200 {"id", "state": "cancelled"}; 404 unknown; 409 final already
// and the dashboard's page and streams (dispatch/dashboard.hpp). Reading is open to whoever
// reaches the address; POST and DELETE need the token given (`Authorization: Bearer TOKEN`):
// 401 without it or with another, 403 when no token was given (a read-only service).
#pragma once

#include <memory>
#include <string>

#include "comutar/result.hpp"
#include "dispatch/dashboard.hpp"
#include "dispatch/dispatcher.hpp"

namespace comutar {

struct HttpOptions {
  std::string host = "127.0.0.1";
  int port = 0;             // 0: any free one
  std::string token;        // empty: read-only
  Dashboard* dashboard = nullptr;  // its routes too, when given (it outlives the API)
  std::size_t threads = 64; // connections served at once (each open event stream holds one)
};

class HttpApi {
 public:
  // Listens on a thread of its own.
  static Result<std::unique_ptr<HttpApi>> start(Dispatcher& dispatcher, const HttpOptions& options);
  ~HttpApi();
  int port() const { return port_; }

 private:
  struct Impl;
  explicit HttpApi(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
  int port_ = 0;
};

}  // namespace comutar
