#include "readout/rootmusic.h"
