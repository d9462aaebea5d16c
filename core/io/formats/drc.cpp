// drc: a Draco file, one triangle mesh with its attributes (draco::Decoder: drc_io.cpp).
#include "io/draco_codec.h"
#include "io/formats.h"

namespace md {

extern const FormatSpec k_drc_format;
constinit const FormatSpec k_drc_format = {
    "drc",
    "application/x-draco",
    true,
    "every Draco attribute; saliency as generic attributes",
    true,
    [](std::string_view b) {
      return b.substr(0, 5) == "DRACO" ? Status::Ok()
                                       : InvalidInput("not a Draco file: the magic 'DRACO' is missing");
    },
    read_drc,
    write_drc_document,
};

}  // namespace md
