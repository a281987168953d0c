#pragma once
// SAR positioning of passive UHF-RFID tags from a flying reader (the sar engine; to be written).
namespace tagforge::readout {}
