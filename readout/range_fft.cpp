#include "readout/range_fft.h"
