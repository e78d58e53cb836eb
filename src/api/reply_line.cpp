#include "reply_line.hpp"

#include <utility>
#include <variant>

#include "reply_text.hpp"

namespace imucal::api {

class ReplyLine::LateSlot {
 public:
  LateSlot(std::weak_ptr<ReplyLine> line, std::size_t slot) : line_(std::move(line)), slot_(slot) {}
  LateSlot(const LateSlot&) = delete;
  LateSlot& operator=(const LateSlot&) = delete;
  // A handler that lets go of every copy without completing the call still gets an answer sent.
  ~LateSlot() {
    complete(RpcError(rpc_code::kInternalError, "internal error: the call was never answered"));
  }

  void complete(const CallOutcome& outcome) {
    // held while filling: the last reply hands the line over and the connection lets go of it
    if (const std::shared_ptr<ReplyLine> line = line_.lock()) line->fill(slot_, outcome);
    line_.reset();
  }

 private:
  std::weak_ptr<ReplyLine> line_;
  std::size_t slot_;
};

void ReplyLine::add(std::string reply) {
  slots_.push_back(Slot{std::move(reply), nullptr, false, true});
}

LateReply ReplyLine::add_later(const nlohmann::json& id, bool notification) {
  slots_.push_back(Slot{{}, id, true, !notification});
  ++outstanding_;
  auto slot = std::make_shared<LateSlot>(weak_from_this(), slots_.size() - 1);
  return [slot](const CallOutcome& outcome) { slot->complete(outcome); };
}

std::string ReplyLine::text() const {
  std::string line;
  for (const Slot& slot : slots_) {
    if (!slot.sends) continue;
    if (batch_) line += line.empty() ? '[' : ',';
    line += slot.reply;
  }
  if (line.empty()) return line;
  if (batch_) line += ']';
  line += '\n';
  return line;
}

void ReplyLine::fill(std::size_t index, const CallOutcome& outcome) {
  Slot& slot = slots_[index];
  if (!slot.awaited) return;  // completed already
  slot.awaited = false;
  --outstanding_;
  if (const auto* result = std::get_if<nlohmann::json>(&outcome)) {
    slot.reply = result_reply_text(slot.id, to_text(*result));
  } else {
    const RpcError& error = std::get<RpcError>(outcome);
    count(counters_.errors);
    slot.reply = to_text(error_reply(slot.id, error.code(), error.what()));
  }
  if (outstanding_ > 0 || !send_) return;
  const auto send = std::exchange(send_, nullptr);
  send(text());
}

}  // namespace imucal::api
