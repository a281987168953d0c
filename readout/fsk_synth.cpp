#include "readout/fsk.h"
