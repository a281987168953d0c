#include "readout/sar.h"
