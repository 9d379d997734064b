// The model-file reader on an already loaded document, for the readers of
// files that extend the model schema (a fit structure): `extra_keys` are
// top-level keys the caller reads itself.
#pragma once

#include <string>
#include <vector>

#include "aerotune/io/model_file.hpp"
#include "aerotune/io/yaml_node.hpp"

namespace aerotune::io_detail {

Model read_model_node(const io::YamlNode& root, const std::vector<std::string>& extra_keys);

}  // namespace aerotune::io_detail
