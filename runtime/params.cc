#include "runtime/params.h"

namespace roost::params_detail {

std::string Where(const ParamContext& ctx, const YAML::Node& n, const std::string& key) {
  std::string s = ctx.file;
  const YAML::Mark m = n.Mark();
  if (m.line >= 0) s += ":" + std::to_string(m.line + 1);
  s += ": ";
  s += ctx.key_prefix;
  if (!key.empty()) s += (ctx.key_prefix.empty() ? "" : ".") + key;
  return s;
}

}  // namespace roost::params_detail
