#include "transport/mavlink_parameter_client.hpp"

#include <algorithm>

namespace imucal::transport {

namespace mav = protocol::mavlink;

void MavlinkParameterClient::read(std::uint8_t sysid, std::uint8_t compid, const std::vector<std::string>& names,
                                  Clock::time_point now, bool bytewise) {
  sysid_ = sysid;
  compid_ = compid;
  bytewise_ = bytewise;
  to_read_.assign(names.rbegin(), names.rend());  // taken from the back, in the given order
  reads_.clear();
  unanswered_.clear();
  values_.clear();
  asked_ = names.size();
  tick(now);
}

bool MavlinkParameterClient::set(const autopilot::Parameters& values, Clock::time_point now) {
  if (setting()) return false;
  set_order_.clear();
  for (const auto& [name, value] : values) set_order_.emplace_back(name, static_cast<float>(value));
  set_index_ = 0;
  set_pending_ = {};
  confirmed_.clear();
  set_unanswered_.clear();
  rejected_.clear();
  last_refused_ = false;
  applied_ = true;
  if (!set_order_.empty()) send_set(now);
  return true;
}

void MavlinkParameterClient::stop() {
  to_read_.clear();
  reads_.clear();
  values_.clear();
  asked_ = 0;
  unanswered_.clear();
  // a set under way ends: what was not confirmed counts as unanswered
  for (; set_index_ < set_order_.size(); ++set_index_) set_unanswered_.push_back(set_order_[set_index_].first);
}

void MavlinkParameterClient::send_read(const std::string& name, Pending& pending, Clock::time_point now) {
  const auto payload = mav::param_request_read_payload(sysid_, compid_, name);
  send_(mav::kMsgParamRequestRead, mav::kCrcExtraParamRequestRead, payload);
  ++pending.attempts;
  pending.deadline = now + kAnswerWait;
}

void MavlinkParameterClient::send_set(Clock::time_point now) {
  const auto& [name, value] = set_order_[set_index_];
  const auto payload = mav::param_set_payload(sysid_, compid_, name, value);
  send_(mav::kMsgParamSet, mav::kCrcExtraParamSet, payload);
  ++set_pending_.attempts;
  set_pending_.deadline = now + kAnswerWait;
}

void MavlinkParameterClient::next_set(Clock::time_point now) {
  ++set_index_;
  set_pending_ = {};
  last_refused_ = false;
  if (setting()) send_set(now);
}

void MavlinkParameterClient::on_param_value(const mav::ParamValue& v, Clock::time_point now) {
  if (const auto it = reads_.find(v.id); it != reads_.end()) {
    values_[v.id] = mav::param_number(v, bytewise_);
    reads_.erase(it);
  } else if (values_.count(v.id) != 0) {
    values_[v.id] = mav::param_number(v, bytewise_);  // an echo of a set, or the autopilot's own change
  }
  if (!setting() || set_order_[set_index_].first != v.id) return;
  if (v.value == set_order_[set_index_].second) {
    confirmed_.push_back(v.id);
    next_set(now);
    return;
  }
  last_refused_ = true;
  last_refused_value_ = v.value;
  if (set_pending_.attempts >= kAttempts) {
    rejected_[v.id] = v.value;
    next_set(now);
  } else {
    send_set(now);
  }
}

void MavlinkParameterClient::tick(Clock::time_point now) {
  for (auto it = reads_.begin(); it != reads_.end();) {
    if (now < it->second.deadline) {
      ++it;
    } else if (it->second.attempts >= kAttempts) {
      unanswered_.push_back(it->first);
      it = reads_.erase(it);
    } else {
      send_read(it->first, it->second, now);
      ++it;
    }
  }
  while (!to_read_.empty() && reads_.size() < kInFlight) {
    const std::string name = to_read_.back();
    to_read_.pop_back();
    send_read(name, reads_[name], now);
  }
  if (setting() && now >= set_pending_.deadline) {
    if (set_pending_.attempts < kAttempts) {
      send_set(now);
    } else {
      const std::string& name = set_order_[set_index_].first;
      if (last_refused_) rejected_[name] = last_refused_value_;
      else set_unanswered_.push_back(name);
      next_set(now);
    }
  }
}

nlohmann::json MavlinkParameterClient::status() const {
  nlohmann::json out = {{"asked", asked_}, {"read", values_.size()}, {"unanswered", unanswered_},
                        {"values", values_}};
  if (applied_) {
    out["apply"] = {{"stage", setting() ? "setting" : "done"},
                    {"confirmed", confirmed_},
                    {"rejected", rejected_},
                    {"unanswered", set_unanswered_},
                    {"requested", set_order_.size()}};
  }
  return out;
}

}  // namespace imucal::transport
