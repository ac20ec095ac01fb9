// The comutar plugin SDK in one include: everything an action plugin needs, nothing more.
#pragma once

#include "comutar/action.hpp"
#include "comutar/constraint.hpp"
#include "comutar/devices.hpp"
#include "comutar/frames.hpp"
#include "comutar/information_type.hpp"
#include "comutar/lists.hpp"
#include "comutar/motion.hpp"
#include "comutar/plugin.hpp"
#include "comutar/query.hpp"
#include "comutar/resource.hpp"
#include "comutar/result.hpp"
#include "comutar/types.hpp"
