// DBC statements that annotate messages and signals: CM_, BA_DEF_/BA_DEF_REL_, BA_DEF_DEF_(_REL_), BA_, BA_REL_,
// VAL_TABLE_, VAL_, SIG_VALTYPE_, SIG_GROUP_, SG_MUL_VAL_, BO_TX_BU_. A reference to an unknown message,
// signal or node is a warning (real files carry stale ones); a syntax error is a DbcError.
#include <string>
#include <utility>

#include "latctl/dbc/codec.hpp"
#include "parser_impl.hpp"

namespace latctl::dbc::detail {

Message* Parser::message_ref(const Token& id_token) {
  const auto file_id = static_cast<std::uint32_t>(parse_uint(id_token, UINT32_MAX, "message id"));
  if (pseudo_message_ids_.count(file_id) != 0) return nullptr;
  const auto it = message_by_file_id_.find(file_id);
  if (it == message_by_file_id_.end()) {
    warn(id_token, "reference to unknown message id " + std::string(id_token.text));
    return nullptr;
  }
  return &db_.messages[it->second];
}

Signal* Parser::signal_ref(Message& m, const Token& name_token) {
  const auto index = static_cast<std::size_t>(&m - db_.messages.data());
  auto& names = signal_by_name_[index];
  const auto it = names.find(std::string(name_token.text));
  if (it == names.end()) {
    warn(name_token, "reference to unknown signal '" + std::string(name_token.text) + "' in message '" + m.name + "'");
    return nullptr;
  }
  return &m.signals[it->second];
}

Node* Parser::node_ref(const Token& name_token) {
  const auto it = node_by_name_.find(std::string(name_token.text));
  if (it == node_by_name_.end()) {
    warn(name_token, "reference to unknown node '" + std::string(name_token.text) + "'");
    return nullptr;
  }
  return &db_.nodes[it->second];
}

std::vector<ValueDescription> Parser::value_list() {
  std::vector<ValueDescription> out;
  while (!accept_punct(';')) {
    const Token& at = lex_.peek();
    // A missing ';' before the end of the file or before the next statement leaves nothing ambiguous.
    if (at.kind == TokenKind::kEnd) {
      warn(at, "value list has no closing ';' at the end of the file");
      return out;
    }
    if (at.kind == TokenKind::kIdent && at.first_on_line && is_statement_keyword(at.text)) {
      warn(at, "value list has no closing ';' before '" + std::string(at.text) + "'");
      return out;
    }
    ValueDescription v;
    v.value = signed_int("a value");
    v.label = expect_string("a value label").value;
    out.push_back(std::move(v));
  }
  return out;
}

// VAL_TABLE_ <name> (<value> "<label>")* ;
void Parser::value_table() {
  const Token name = expect_ident("a value table name");
  db_.value_tables.push_back(ValueTable{std::string(name.text), value_list()});
}

// CM_ [BU_ <node> | BO_ <id> | SG_ <id> <signal> | EV_ <name>] "<text>" ;
void Parser::comment() {
  const Token& next = lex_.peek();
  if (next.kind == TokenKind::kString) {
    db_.comment = lex_.next().value;
    expect_punct(';');
    return;
  }
  const Token object = expect_ident("BU_, BO_, SG_, EV_ or a comment string");
  if (object.text == "BU_") {
    Node* n = node_ref(expect_ident("a node name"));
    std::string text = expect_string("the comment").value;
    if (n) n->comment = std::move(text);
  } else if (object.text == "BO_") {
    Message* m = message_ref(expect_number("a message id"));
    std::string text = expect_string("the comment").value;
    if (m) m->comment = std::move(text);
  } else if (object.text == "SG_") {
    Message* m = message_ref(expect_number("a message id"));
    const Token sig = expect_ident("a signal name");
    std::string text = expect_string("the comment").value;
    if (m) {
      if (Signal* s = signal_ref(*m, sig)) s->comment = std::move(text);
    }
  } else if (object.text == "EV_") {
    static_cast<void>(expect_ident("an environment variable name"));
    static_cast<void>(expect_string("the comment"));
  } else {
    lex_.fail(object, "expected BU_, BO_, SG_ or EV_ after CM_, found " + describe(object));
  }
  expect_punct(';');
}

// BA_DEF_ [BU_|BO_|SG_|EV_] "<name>" INT|HEX|FLOAT <min> <max> | STRING | ENUM "<a>","<b>"... ;
// BA_DEF_REL_ BU_SG_REL_|BU_BO_REL_|BU_EV_REL_ "<name>" <type ...> ;
void Parser::attribute_definition(bool relation) {
  AttributeDefinition def;
  if (relation) {
    const Token obj = expect_ident("BU_SG_REL_, BU_BO_REL_ or BU_EV_REL_");
    if (obj.text != "BU_SG_REL_" && obj.text != "BU_BO_REL_" && obj.text != "BU_EV_REL_") {
      lex_.fail(obj, "expected BU_SG_REL_, BU_BO_REL_ or BU_EV_REL_, found " + describe(obj));
    }
    def.object = AttributeObject::kRelation;
  } else if (lex_.peek().kind == TokenKind::kIdent) {
    const Token obj = lex_.next();
    if (obj.text == "BU_") {
      def.object = AttributeObject::kNode;
    } else if (obj.text == "BO_") {
      def.object = AttributeObject::kMessage;
    } else if (obj.text == "SG_") {
      def.object = AttributeObject::kSignal;
    } else if (obj.text == "EV_") {
      def.object = AttributeObject::kEnvVar;
    } else {
      lex_.fail(obj, "expected BU_, BO_, SG_, EV_ or the attribute name, found " + describe(obj));
    }
  }
  const Token name_tok = expect_string("the attribute name");
  def.name = name_tok.value;
  const Token type = expect_ident("the attribute type (INT, HEX, FLOAT, STRING, ENUM)");
  if (type.text == "INT" || type.text == "HEX" || type.text == "FLOAT") {
    def.type = type.text == "INT"   ? AttributeType::kInt
               : type.text == "HEX" ? AttributeType::kHex
                                    : AttributeType::kFloat;
    def.minimum = signed_double("the attribute minimum");
    def.maximum = signed_double("the attribute maximum");
  } else if (type.text == "STRING") {
    def.type = AttributeType::kString;
  } else if (type.text == "ENUM") {
    def.type = AttributeType::kEnum;
    if (lex_.peek().kind == TokenKind::kString) {
      def.enum_values.push_back(lex_.next().value);
      while (accept_punct(',')) def.enum_values.push_back(expect_string("an ENUM value").value);
    }
  } else {
    lex_.fail(type, "unknown attribute type " + describe(type) + " (expected INT, HEX, FLOAT, STRING or ENUM)");
  }
  expect_punct(';');
  if (attribute_def_by_name_.count(def.name) != 0) {
    warn(name_tok, "attribute '" + def.name + "' defined twice; the later definition wins");
    db_.attribute_definitions[attribute_def_by_name_[def.name]] = std::move(def);
    return;
  }
  attribute_def_by_name_.emplace(def.name, db_.attribute_definitions.size());
  db_.attribute_definitions.push_back(std::move(def));
}

// BA_DEF_DEF_ "<name>" <value> ;
void Parser::attribute_default(bool /*relation*/) {
  const Token name = expect_string("the attribute name");
  AttributeValue v = attribute_value();
  expect_punct(';');
  const auto it = attribute_def_by_name_.find(name.value);
  if (it == attribute_def_by_name_.end()) {
    warn(name, "default for undefined attribute '" + name.value + "'");
    return;
  }
  db_.attribute_definitions[it->second].default_value = std::move(v);
}

// BA_ "<name>" [BU_ <node> | BO_ <id> | SG_ <id> <signal> | EV_ <name>] <value> ;
void Parser::attribute_value_statement() {
  const Token name = expect_string("the attribute name");
  std::vector<NamedAttribute>* target = &db_.network_attributes;
  bool known_target = true;
  if (lex_.peek().kind == TokenKind::kIdent) {
    const Token obj = lex_.next();
    if (obj.text == "BU_") {
      Node* n = node_ref(expect_ident("a node name"));
      known_target = n != nullptr;
      if (n) target = &n->attributes;
    } else if (obj.text == "BO_") {
      Message* m = message_ref(expect_number("a message id"));
      known_target = m != nullptr;
      if (m) target = &m->attributes;
    } else if (obj.text == "SG_") {
      Message* m = message_ref(expect_number("a message id"));
      const Token sig = expect_ident("a signal name");
      Signal* s = m ? signal_ref(*m, sig) : nullptr;
      known_target = s != nullptr;
      if (s) target = &s->attributes;
    } else if (obj.text == "EV_") {
      static_cast<void>(expect_ident("an environment variable name"));
      known_target = false;
    } else {
      lex_.fail(obj, "expected BU_, BO_, SG_, EV_ or a value after the attribute name, found " + describe(obj));
    }
  }
  AttributeValue v = attribute_value();
  expect_punct(';');
  if (attribute_def_by_name_.count(name.value) == 0) warn(name, "value for undefined attribute '" + name.value + "'");
  if (known_target) target->push_back(NamedAttribute{name.value, std::move(v)});
}

// BA_REL_ "<name>" BU_SG_REL_ <node> SG_ <id> <signal> <value> ; (and BU_BO_REL_ / BU_EV_REL_ forms).
// Node-relation attributes say nothing latctl uses; the syntax is checked and the value dropped.
void Parser::attribute_relation_value(const Token& keyword) {
  static_cast<void>(expect_string("the attribute name"));
  const Token rel = expect_ident("BU_SG_REL_, BU_BO_REL_ or BU_EV_REL_");
  static_cast<void>(expect_ident("a node name"));
  if (rel.text == "BU_SG_REL_") {
    expect_keyword("SG_");
    static_cast<void>(expect_number("a message id"));
    static_cast<void>(expect_ident("a signal name"));
  } else if (rel.text == "BU_BO_REL_") {
    static_cast<void>(expect_number("a message id"));
  } else if (rel.text == "BU_EV_REL_") {
    static_cast<void>(expect_ident("an environment variable name"));
  } else {
    lex_.fail(rel, "expected BU_SG_REL_, BU_BO_REL_ or BU_EV_REL_ in '" + std::string(keyword.text) + "', found " +
                       describe(rel));
  }
  static_cast<void>(attribute_value());
  expect_punct(';');
}

// VAL_ <id> <signal> (<value> "<label>")* ;   or   VAL_ <env var> (<value> "<label>")* ;
void Parser::value_descriptions() {
  if (lex_.peek().kind == TokenKind::kIdent) {
    static_cast<void>(lex_.next());
    static_cast<void>(value_list());
    return;
  }
  Message* m = message_ref(expect_number("a message id or environment variable"));
  const Token sig = expect_ident("a signal name");
  auto values = value_list();
  if (m) {
    if (Signal* s = signal_ref(*m, sig)) s->values = std::move(values);
  }
}

// SIG_VALTYPE_ <id> <signal> [:] 0|1|2 ;
void Parser::signal_value_type() {
  Message* m = message_ref(expect_number("a message id"));
  const Token sig = expect_ident("a signal name");
  accept_punct(':');
  const Token type_tok = expect_number("the value type (0, 1 or 2)");
  const auto type = parse_uint(type_tok, 2, "value type");
  expect_punct(';');
  if (!m) return;
  Signal* s = signal_ref(*m, sig);
  if (!s) return;
  if (type == 1 && s->desc.layout.length != 32) {
    lex_.fail(type_tok, "signal '" + s->name + "' is declared IEEE float but has " +
                            std::to_string(s->desc.layout.length) + " bits (needs 32)");
  }
  if (type == 2 && s->desc.layout.length != 64) {
    lex_.fail(type_tok, "signal '" + s->name + "' is declared IEEE double but has " +
                            std::to_string(s->desc.layout.length) + " bits (needs 64)");
  }
  s->desc.layout.value_type = type == 1 ? ValueType::kFloat32 : type == 2 ? ValueType::kFloat64 : ValueType::kInteger;
}

// SIG_GROUP_ <id> <name> <repetitions> : <signal>* ;
void Parser::signal_group() {
  const Token id = expect_number("a message id");
  const Token name = expect_ident("a signal group name");
  static_cast<void>(parse_uint(expect_number("the repetitions"), UINT32_MAX, "repetitions"));
  expect_punct(':');
  SignalGroup g;
  g.name = std::string(name.text);
  while (lex_.peek().kind == TokenKind::kIdent) {
    g.signals.emplace_back(lex_.next().text);
    accept_punct(',');
  }
  expect_punct(';');
  if (Message* m = message_ref(id)) {
    g.message_id = m->id;
    db_.signal_groups.push_back(std::move(g));
  }
}

// SG_MUL_VAL_ <id> <signal> <multiplexer> <lo>-<hi> [, <lo>-<hi>]* ;
void Parser::extended_multiplexing() {
  Message* m = message_ref(expect_number("a message id"));
  const Token sig = expect_ident("a multiplexed signal name");
  const Token mux = expect_ident("a multiplexer signal name");
  std::vector<MuxRange> ranges;
  do {
    const Token lo_tok = expect_number("a range start");
    const std::uint64_t lo = parse_uint(lo_tok, UINT64_MAX, "range start");
    expect_punct('-');
    const std::uint64_t hi = parse_uint(expect_number("a range end"), UINT64_MAX, "range end");
    if (hi < lo) lex_.fail(lo_tok, "multiplexer range " + std::to_string(lo) + "-" + std::to_string(hi) + " is empty");
    ranges.push_back({lo, hi});
  } while (accept_punct(','));
  expect_punct(';');
  if (!m) return;
  Signal* s = signal_ref(*m, sig);
  Signal* x = signal_ref(*m, mux);
  if (!s || !x) return;
  if (!x->is_multiplexer) lex_.fail(mux, "'" + x->name + "' is used as a multiplexer but is not marked M or mNM");
  if (s == x) lex_.fail(mux, "signal '" + s->name + "' cannot multiplex itself");
  if (!s->mux_value) lex_.fail(sig, "signal '" + s->name + "' has SG_MUL_VAL_ but no mN indicator");
  s->multiplexer = static_cast<std::size_t>(x - m->signals.data());
  if (!s->extended_mux) s->mux_ranges.clear();
  s->extended_mux = true;
  s->mux_ranges.insert(s->mux_ranges.end(), ranges.begin(), ranges.end());
}

// BO_TX_BU_ <id> : <node> [, <node>]* ;
void Parser::message_transmitters() {
  Message* m = message_ref(expect_number("a message id"));
  expect_punct(':');
  std::vector<std::string> nodes;
  while (lex_.peek().kind == TokenKind::kIdent) {
    nodes.emplace_back(lex_.next().text);
    accept_punct(',');
  }
  expect_punct(';');
  if (m) m->extra_transmitters = std::move(nodes);
}

}  // namespace latctl::dbc::detail
