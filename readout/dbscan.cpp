#include "readout/dbscan.h"
