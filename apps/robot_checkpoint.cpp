// SPDX-License-Identifier: MIT
#include "apps/robot_checkpoint.hpp"

#include <cmath>
#include <stdexcept>
#include <utility>

#include "io/results_writer.hpp"

namespace ctrfe::app {

namespace {

using Arrays = std::vector<std::pair<std::string, std::vector<double>>>;

void put_shell(Arrays& a, const std::string& tube, const kernels::ShellSystem::State& s) {
  a.push_back({tube + "_x", s.x});
  a.push_back({tube + "_director", s.v});
  a.push_back({tube + "_v1", s.v1});
  a.push_back({tube + "_v2", s.v2});
}

kernels::ShellSystem::State get_shell(const ResumeData& d, const std::string& tube) {
  return {d.at(tube + "_x"), d.at(tube + "_director"), d.at(tube + "_v1"), d.at(tube + "_v2")};
}

std::vector<double> flags_as_doubles(const std::vector<char>& f) { return {f.begin(), f.end()}; }

std::vector<char> doubles_as_flags(const std::vector<double>& d) {
  std::vector<char> f(d.size());
  for (std::size_t i = 0; i < d.size(); ++i) f[i] = d[i] != 0.0 ? 1 : 0;
  return f;
}

}  // namespace

void save_robot_checkpoint(const std::string& path, const drivers::RobotCheckpoint& c) {
  const drivers::ActuationResume& a = c.actuation;
  ResumeData d;
  d.scene_text = c.scene_text;
  d.arrays = {{"time", {a.time}},
              {"leg", {double(a.leg)}},
              {"unwrapped", {a.unwrapped}},
              {"last_backbone", {c.last_backbone}}};
  put_shell(d.arrays, "outer", a.outer);
  put_shell(d.arrays, "inner", a.inner);
  d.arrays.push_back({"velocity", a.velocity});
  d.arrays.push_back({"acceleration", a.acceleration});
  d.arrays.push_back({"contact_lambda", a.contact.pair.lambda});
  d.arrays.push_back({"contact_had_contact", flags_as_doubles(a.contact.pair.had_contact)});
  d.arrays.push_back({"iteration_multiplier", a.contact.multiplier});
  d.arrays.push_back({"iteration_has_multiplier", flags_as_doubles(a.contact.has_multiplier)});
  d.arrays.push_back({"previous_lambda", a.contact.previous_lambda});
  d.arrays.push_back({"accepted_times", {a.contact.previous_time, a.contact.time}});
  // The accepted steps, one array per field the resumed run reads.
  std::vector<double> step, time, dt, leg, alpha_m, alpha_L, torque, work;
  for (const drivers::ActuationStep& s : a.history) {
    step.push_back(double(s.step));
    time.push_back(s.time);
    dt.push_back(s.dt);
    leg.push_back(double(s.leg));
    alpha_m.push_back(s.alpha_m_deg);
    alpha_L.push_back(s.alpha_L_deg);
    torque.push_back(s.motor_torque);
    work.push_back(s.input_work);
  }
  d.arrays.push_back({"history_step", step});
  d.arrays.push_back({"history_time", time});
  d.arrays.push_back({"history_dt", dt});
  d.arrays.push_back({"history_leg", leg});
  d.arrays.push_back({"history_alpha_m_deg", alpha_m});
  d.arrays.push_back({"history_alpha_L_deg", alpha_L});
  d.arrays.push_back({"history_motor_torque", torque});
  d.arrays.push_back({"history_input_work", work});
  write_checkpoint(path, c.partial, d);
}

drivers::RobotCheckpoint load_robot_checkpoint(const std::string& path) {
  auto [partial, d] = read_checkpoint(path);
  const auto fail = [&path](const std::string& what) {
    return std::runtime_error("read_checkpoint: '" + path + "': /checkpoint/arrays/" + what);
  };
  const auto scalar = [&](const char* name) {
    const std::vector<double>& a = d.at(name);
    if (a.size() != 1)
      throw fail(std::string(name) + " has " + std::to_string(a.size()) + " values, expected 1");
    return a.front();
  };
  drivers::RobotCheckpoint c;
  c.scene_text = d.scene_text;
  drivers::ActuationResume& a = c.actuation;
  a.time = scalar("time");
  a.leg = std::size_t(std::llround(scalar("leg")));
  a.unwrapped = scalar("unwrapped");
  c.last_backbone = scalar("last_backbone");
  a.outer = get_shell(d, "outer");
  a.inner = get_shell(d, "inner");
  a.velocity = d.at("velocity");
  a.acceleration = d.at("acceleration");
  a.contact.pair.lambda = d.at("contact_lambda");
  a.contact.pair.had_contact = doubles_as_flags(d.at("contact_had_contact"));
  a.contact.multiplier = d.at("iteration_multiplier");
  a.contact.has_multiplier = doubles_as_flags(d.at("iteration_has_multiplier"));
  a.contact.previous_lambda = d.at("previous_lambda");
  const std::vector<double>& times = d.at("accepted_times");
  if (times.size() != 2)
    throw fail("accepted_times has " + std::to_string(times.size()) + " values, expected 2");
  a.contact.previous_time = times[0];
  a.contact.time = times[1];
  const std::vector<double>& step = d.at("history_step");
  const char* fields[] = {"history_time",        "history_dt",          "history_leg",
                          "history_alpha_m_deg", "history_alpha_L_deg", "history_motor_torque",
                          "history_input_work"};
  for (const char* f : fields)
    if (d.at(f).size() != step.size())
      throw fail(std::string(f) + " has " + std::to_string(d.at(f).size()) +
                 " values, history_step " + std::to_string(step.size()));
  if (step.empty()) throw fail("history_step is empty");
  a.history.resize(step.size());
  for (std::size_t k = 0; k < step.size(); ++k) {
    drivers::ActuationStep& s = a.history[k];
    s.step = long(std::llround(step[k]));
    s.time = d.at("history_time")[k];
    s.dt = d.at("history_dt")[k];
    s.leg = std::size_t(std::llround(d.at("history_leg")[k]));
    s.alpha_m_deg = d.at("history_alpha_m_deg")[k];
    s.alpha_L_deg = d.at("history_alpha_L_deg")[k];
    s.motor_torque = d.at("history_motor_torque")[k];
    s.input_work = d.at("history_input_work")[k];
  }
  c.partial = std::move(partial);
  return c;
}

}  // namespace ctrfe::app
