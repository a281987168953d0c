#pragma once
// FFTW's planner is not thread-safe: every plan creation and destruction in the readout library
// holds this one mutex (defined in readout/slant/rootmusic.cpp).
#include <mutex>

namespace tagforge::readout {
std::mutex& fftwPlannerMutex();
}
namespace tagforge::readout::hardware {
using tagforge::readout::fftwPlannerMutex;
}
