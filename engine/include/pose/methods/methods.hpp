#pragma once
/// The methods module: the registry of the paper's seven methods, the parameter profiles
/// every module's options come from, and the planner as a robot's command source.
#include "pose/methods/planner_tour.hpp"
#include "pose/methods/profile.hpp"
#include "pose/methods/registry.hpp"
