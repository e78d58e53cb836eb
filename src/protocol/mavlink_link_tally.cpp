#include "protocol/mavlink_link_tally.hpp"

#include <algorithm>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace imucal::protocol {

MavlinkLinkTally::Component* MavlinkLinkTally::component(std::uint8_t sysid, std::uint8_t compid,
                                                         bool create) noexcept {
  for (std::size_t i = 0; i < component_count_; ++i) {
    if (components_[i].sysid == sysid && components_[i].compid == compid) return &components_[i];
  }
  if (!create || component_count_ == kComponents) return nullptr;
  Component& c = components_[component_count_++];
  c.sysid = sysid;
  c.compid = compid;
  return &c;
}

void MavlinkLinkTally::verified(std::uint8_t sysid, std::uint8_t compid) noexcept {
  if (Component* c = component(sysid, compid, true)) ++c->frames;
}

void MavlinkLinkTally::checksum_failed(std::uint8_t sysid, std::uint8_t compid,
                                       std::uint32_t msgid) noexcept {
  // Only a verified frame makes a component: failures on noise carry made-up headers and
  // must not take the places of real senders. A failure of no known component is kept by
  // its header in the failure table, and shows as a component without frames.
  if (Component* c = component(sysid, compid, false)) ++c->checksum_errors;
  for (std::size_t i = 0; i < failure_count_; ++i) {
    Failure& f = failures_[i];
    if (f.sysid == sysid && f.compid == compid && f.msgid == msgid) {
      ++f.count;
      return;
    }
  }
  if (failure_count_ == kFailureKinds) {
    ++other_failures_;
    return;
  }
  failures_[failure_count_++] = Failure{sysid, compid, msgid, 1};
}

nlohmann::json MavlinkLinkTally::to_json() const {
  std::vector<const Component*> order;
  for (std::size_t i = 0; i < component_count_; ++i) order.push_back(&components_[i]);
  std::stable_sort(order.begin(), order.end(), [](const Component* a, const Component* b) {
    return a->frames + a->checksum_errors > b->frames + b->checksum_errors;
  });
  // Failures of headers that never sent a verified frame, gathered by header.
  std::vector<Component> unverified;
  for (std::size_t i = 0; i < failure_count_; ++i) {
    const Failure& f = failures_[i];
    bool known = false;
    for (std::size_t j = 0; j < component_count_; ++j)
      known = known || (components_[j].sysid == f.sysid && components_[j].compid == f.compid);
    if (known) continue;
    auto it = std::find_if(unverified.begin(), unverified.end(), [&](const Component& c) {
      return c.sysid == f.sysid && c.compid == f.compid;
    });
    if (it == unverified.end()) it = unverified.insert(unverified.end(), Component{f.sysid, f.compid, 0, 0});
    it->checksum_errors += f.count;
  }
  std::stable_sort(unverified.begin(), unverified.end(), [](const Component& a, const Component& b) {
    return a.checksum_errors > b.checksum_errors;
  });
  for (const Component& c : unverified) order.push_back(&c);
  nlohmann::json out = nlohmann::json::array();
  for (const Component* c : order) {
    nlohmann::json by_message = nlohmann::json::object();
    for (std::size_t i = 0; i < failure_count_; ++i) {
      const Failure& f = failures_[i];
      if (f.sysid == c->sysid && f.compid == c->compid)
        by_message[std::to_string(f.msgid)] = f.count;
    }
    nlohmann::json row = {{"sysid", c->sysid},
                          {"compid", c->compid},
                          {"frames", c->frames},
                          {"checksum_errors", c->checksum_errors}};
    if (!by_message.empty()) row["checksum_errors_by_message"] = by_message;
    out.push_back(row);
  }
  if (other_failures_ > 0) out.push_back({{"other_checksum_errors", other_failures_}});
  return out;
}

}  // namespace imucal::protocol
