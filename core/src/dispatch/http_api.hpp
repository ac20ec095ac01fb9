// The task service over HTTP/JSON (`comutar dispatcher --http PORT`), on cpp-httplib (Debian's
// libcpp-httplib-dev): the same Dispatcher::handle as the DDS topics, documented by
// docs/schemas/tasks.openapi.json.
//   POST   /api/tasks       a scenario's task entry {"id"?, "kind", "at"?, "params"?}
//                           201 {"id"} stored; 400 {"error"} with the JSON path, nothing stored
//   GET    /api/tasks       200 [task, ...]
//   GET    /api/tasks/{id}  200 task with its history; 404
//   DELETE /api/tasks/{id}  200 {"id", "state": "cancelled"}; 404 unknown; 409 final already
#pragma once

#include <memory>
#include <string>

#include "comutar/result.hpp"
#include "dispatch/dispatcher.hpp"

namespace comutar {

class HttpApi {
 public:
  // Listens on host:port (port 0: any free one) on a thread of its own.
  static Result<std::unique_ptr<HttpApi>> start(Dispatcher& dispatcher, const std::string& host, int port);
  ~HttpApi();
  int port() const { return port_; }

 private:
  struct Impl;
  explicit HttpApi(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
  int port_ = 0;
};

}  // namespace comutar
