#include "dispatch/http_api.hpp"

#include <httplib.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <future>
#include <thread>

#include "dispatch/task_json.hpp"

namespace comutar {

namespace {

using json = nlohmann::json;

void send_json(httplib::Response& res, int status, const json& body) {
  res.status = status;
  res.set_content(body.dump(2) + "\n", "application/json");
}

void send_error(httplib::Response& res, int status, const std::string& why) { send_json(res, status, {{"error", why}}); }

}  // namespace

struct HttpApi::Impl {
  Dispatcher& dispatcher;
  HttpOptions options;
  httplib::Server server;
  std::thread thread;
  std::atomic<std::uint64_t> next{1};

  Impl(Dispatcher& d, HttpOptions o) : dispatcher(d), options(std::move(o)) {}

  // Whether a request that changes the table may: false with the error response set.
  bool allowed(const httplib::Request& req, httplib::Response& res) const {
    if (options.token.empty()) {
      send_error(res, 403, "read-only: this dispatcher was started without --http-token, so nothing can be submitted or cancelled over HTTP");
      return false;
    }
    if (req.get_header_value("Authorization") != "Bearer " + options.token) {
      res.set_header("WWW-Authenticate", "Bearer");
      send_error(res, 401, "a token is needed: send 'Authorization: Bearer <the dispatcher's --http-token>'");
      return false;
    }
    return true;
  }

  // One request through the dispatcher's one code path; its reply, or none within `timeout`.
  std::optional<TaskReplyMessage> ask(TaskRequestMessage request, const httplib::Request& from, double timeout) {
    request.requester = "http:" + from.remote_addr;
    request.request_id = "http/" + std::to_string(next++);
    auto done = std::make_shared<std::promise<TaskReplyMessage>>();
    auto answer = done->get_future();
    dispatcher.handle(request, [done](const TaskReplyMessage& r) { done->set_value(r); });
    if (answer.wait_for(std::chrono::duration<double>(timeout)) != std::future_status::ready) return std::nullopt;
    return answer.get();
  }

  void submit(const httplib::Request& req, httplib::Response& res) {
    if (!allowed(req, res)) return;
    auto entry = parse_task_entry(req.body, false);
    if (!entry.ok()) {
      return send_error(res, 400, issues_on_one_line(entry.errors) + " (nothing stored)");
    }
    auto reply = ask(submission_of(*entry.value), req, 10.0);
    if (!reply) return send_error(res, 504, "the dispatcher did not answer");
    if (!reply->accepted) {
      const bool unavailable = reply->error.rfind("not stored", 0) == 0 || reply->error.rfind("standby", 0) == 0;
      return send_error(res, unavailable ? 503 : 400, reply->error + " (nothing stored)");
    }
    res.set_header("Location", "/api/tasks/" + reply->task_id);
    send_json(res, 201, {{"id", reply->task_id}, {"state", "pending"}});
  }

  void cancel(const httplib::Request& req, httplib::Response& res) {
    if (!allowed(req, res)) return;
    const std::string id = req.matches[1];
    if (!dispatcher.status(id)) return send_error(res, 404, "no task " + id);
    TaskRequestMessage request;
    request.op = TaskOp::kCancel;
    request.task_id = id;
    auto reply = ask(request, req, 10.0);
    if (!reply) return send_error(res, 504, "the dispatcher did not answer within 10 s");
    if (!reply->accepted) return send_error(res, reply->error.rfind("standby", 0) == 0 ? 503 : 409, reply->error);
    send_json(res, 200, {{"id", id}, {"state", "cancelled"}});
  }

  void routes() {
    server.Post("/api/tasks", [this](const httplib::Request& req, httplib::Response& res) { submit(req, res); });
    server.Get("/api/tasks", [this](const httplib::Request&, httplib::Response& res) {
      json all = json::array();
      for (const TaskStatusMessage& s : dispatcher.table()) all.push_back(task_to_json(s, false));
      send_json(res, 200, all);
    });
    server.Get(R"(/api/tasks/([A-Za-z0-9_\-]+))", [this](const httplib::Request& req, httplib::Response& res) {
      const std::string id = req.matches[1];
      auto s = dispatcher.status(id);
      if (!s) return send_error(res, 404, "no task " + id);
      send_json(res, 200, task_to_json(*s, true));
    });
    server.Delete(R"(/api/tasks/([A-Za-z0-9_\-]+))",
                  [this](const httplib::Request& req, httplib::Response& res) { cancel(req, res); });
    if (options.dashboard != nullptr) options.dashboard->add_routes(server);
    server.set_error_handler([](const httplib::Request& req, httplib::Response& res) {
      if (!res.body.empty()) return;
      send_error(res, res.status, req.method + " " + req.path + (res.status == 404 ? ": no such resource (the API is /api/tasks, the dashboard /)"
                                                                                  : ": refused (HTTP " + std::to_string(res.status) + ")"));
    });
    server.set_exception_handler([](const httplib::Request&, httplib::Response& res, std::exception_ptr) {
      send_error(res, 500, "internal error");
    });
  }
};

HttpApi::HttpApi(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

Result<std::unique_ptr<HttpApi>> HttpApi::start(Dispatcher& dispatcher, const HttpOptions& options) {
  auto impl = std::make_unique<Impl>(dispatcher, options);
  const std::size_t threads = std::max<std::size_t>(2, options.threads);
  impl->server.new_task_queue = [threads] { return new httplib::ThreadPool(threads); };
  impl->server.set_payload_max_length(1 << 20);  // a task entry is small; a larger body is refused (413)
  impl->routes();
  const std::string& host = options.host;
  const int port = options.port;
  int bound = port;
  if (port == 0) {
    bound = impl->server.bind_to_any_port(host.c_str());
  } else if (!impl->server.bind_to_port(host.c_str(), port)) {
    bound = -1;
  }
  if (bound <= 0) {
    return Error(ErrorCode::kFailedPrecondition, "cannot listen on " + host + ":" + std::to_string(port) +
                                                     " (in use, or not an address of this machine)");
  }
  Impl* raw = impl.get();
  impl->thread = std::thread([raw] { raw->server.listen_after_bind(); });
  std::unique_ptr<HttpApi> api(new HttpApi(std::move(impl)));
  api->port_ = bound;
  return api;
}

HttpApi::~HttpApi() {
  if (impl_->options.dashboard != nullptr) impl_->options.dashboard->stop();  // its streams end
  impl_->server.stop();
  if (impl_->thread.joinable()) impl_->thread.join();
}

}  // namespace comutar
