#include "selection_options.h"

namespace imdial::tools {

void add_selection_options(CLI::App& app, SelectionArgs& args, const std::string& what) {
  args.where_option = app.add_option("--where", args.where,
                 what + " only the records this matches, e.g. 'split == val and category == \"coke can\"' "
                        "(fields: split id image category target.category regions candidates rounds utterance "
                        "question answer finding has_cloud; validators/README.md)");
  app.add_option("--ids", args.ids, what + " only the records whose ids this file lists (one per line, # comments)");
}

Result<validators::Selection> selection_from(const SelectionArgs& args) {
  // An empty --where (an unset shell variable) is the parser's "an empty expression", not "all".
  if (args.where_option && args.where_option->count() > 0 && args.where.empty()) {
    auto empty = validators::RecordFilter::parse("");
    if (!empty) return empty.error();
  }
  return validators::make_selection(args.where, args.ids);
}

}  // namespace imdial::tools
