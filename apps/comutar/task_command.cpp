// `comutar task submit|list|show|cancel`: a dispatcher's tasks over DDS (docs/dispatcher.md).
#include <unistd.h>

#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "dispatch/task_client.hpp"
#include "dispatch/task_json.hpp"
#include "manifest/manifest.hpp"
#include "model/format.hpp"

namespace comutar::cli {

namespace {

using json = nlohmann::json;

// The command's participant and client; an error says what is missing.
struct Session {
  InformationTypeRegistry types = InformationTypeRegistry::with_builtins();
  std::unique_ptr<DataPlane> plane;
  std::optional<TaskClient> client;
};

Result<std::unique_ptr<Session>> connect(const DomainOptions& domain) {
  auto s = std::make_unique<Session>();
  const std::string me = "cli-" + std::to_string(::getpid());
  COMUTAR_ASSIGN_OR_RETURN(s->plane, open_plane(domain, s->types, "comutar-task"));
  COMUTAR_ASSIGN_OR_RETURN(TaskClient client, TaskClient::create(*s->plane, me));
  s->client.emplace(std::move(client));
  return s;
}

std::string no_dispatcher(const DomainOptions& domain) {
  return "no dispatcher answered on domain " + std::to_string(domain.domain) + " within " + format_number(domain.wait) +
         " s (start one: comutar dispatcher -d " + std::to_string(domain.domain) + " --store FILE; or raise --wait)";
}

int fail(const std::string& why) {
  std::cerr << "error: " << why << "\n";
  return 1;
}

// A request answered, or the exit code and message of why not.
int ask(const DomainOptions& domain, TaskRequestMessage request, TaskReplyMessage& reply) {
  auto session = connect(domain);
  if (!session) return fail(session.error().message());
  auto r = (*session)->client->request(std::move(request), domain.wait);
  if (!r) return fail(r.error().code() == ErrorCode::kNotFound ? no_dispatcher(domain) : r.error().message());
  reply = *r;
  return 0;
}

Result<std::vector<TaskStatusMessage>> fetch_table(const DomainOptions& domain) {
  COMUTAR_ASSIGN_OR_RETURN(auto session, connect(domain));
  auto table = session->client->table(domain.wait);
  if (!table && table.error().code() == ErrorCode::kNotFound && table.error().message().rfind("no dispatcher", 0) == 0) {
    return Error(ErrorCode::kNotFound, no_dispatcher(domain));
  }
  return table;
}

}  // namespace

int task_submit(const DomainOptions& domain, const TaskCommandOptions& options) {
  json params = json::object();
  for (const std::string& p : options.params) {
    auto a = parse_param_assignment(p);
    if (!a) {
      std::cerr << "error: " << a.error().message() << "\n";
      return 2;
    }
    std::visit([&](const auto& v) { params[a->first] = v; }, a->second);
  }
  TaskRequestMessage request;
  request.op = TaskOp::kSubmit;
  request.task_id = options.id;
  request.kind = options.kind;
  request.params_json = params.dump();
  request.at = options.at;
  TaskReplyMessage reply;
  if (int code = ask(domain, request, reply); code != 0) return code;
  if (!reply.accepted) return fail("task refused by " + reply.dispatcher + ", nothing stored: " + reply.error);
  std::cout << reply.task_id << "\n";
  return 0;
}

int task_cancel(const DomainOptions& domain, const TaskCommandOptions& options) {
  TaskRequestMessage request;
  request.op = TaskOp::kCancel;
  request.task_id = options.id;
  TaskReplyMessage reply;
  if (int code = ask(domain, request, reply); code != 0) return code;
  if (!reply.accepted) return fail(reply.error);
  std::cout << "task " << options.id << " cancelled\n";
  return 0;
}

int task_list(const DomainOptions& domain, const TaskCommandOptions& options) {
  auto table = fetch_table(domain);
  if (!table) return fail(table.error().message());
  if (options.json) {
    json all = json::array();
    for (const auto& s : *table) all.push_back(task_to_json(s, false));
    std::cout << all.dump(2) << "\n";
    return 0;
  }
  std::cout << std::left << std::setw(16) << "ID" << std::setw(14) << "KIND" << std::setw(11) << "STATE" << std::setw(9)
            << "PROGRESS" << "COALITION\n";
  for (const auto& s : *table) {
    std::string coalition;
    for (const auto& m : s.coalition) coalition += (coalition.empty() ? "" : " ") + m;
    std::cout << std::setw(16) << s.task_id << std::setw(14) << s.kind << std::setw(11) << s.state << std::setw(9)
              << (format_fixed(100 * s.progress, 0) + "%") << coalition << "\n";
  }
  return 0;
}

int task_show(const DomainOptions& domain, const TaskCommandOptions& options) {
  auto table = fetch_table(domain);
  if (!table) return fail(table.error().message());
  auto it = std::find_if(table->begin(), table->end(), [&](const TaskStatusMessage& s) { return s.task_id == options.id; });
  if (it == table->end()) return fail("no task " + options.id + " (the dispatcher holds " + std::to_string(table->size()) + ")");
  if (options.json) {
    std::cout << task_to_json(*it, true).dump(2) << "\n";
    return 0;
  }
  std::cout << "task " << it->task_id << " (" << it->kind << ") " << it->state << ", " << format_fixed(100 * it->progress, 0)
            << "% done, allocated " << it->allocations << " time(s)\n";
  std::cout << "  params: " << it->params_json << "\n";
  if (!it->lead.empty()) {
    std::cout << "  lead: " << it->lead << "; coalition:";
    for (const auto& m : it->coalition) std::cout << " " << m;
    std::cout << "\n";
  }
  if (!it->reason.empty()) std::cout << "  reason: " << it->reason << "\n";
  for (const auto& step : it->history) {
    std::cout << "  t=" << format_fixed(step.t) << " " << step.what << " -> " << step.state
              << (step.detail.empty() ? "" : ": " + step.detail) << "\n";
  }
  return 0;
}

}  // namespace comutar::cli
