// Internal: the parser's state and statement handlers, split over parser.cpp (driver, BO_/SG_, header
// statements), parser_meta.cpp (CM_, BA_*, VAL_*, SIG_VALTYPE_, SG_MUL_VAL_, SIG_GROUP_, BO_TX_BU_) and
// resolve.cpp (multiplexer links, cycle times, E2E profile) so each file stays one concept.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "latctl/dbc/database.hpp"
#include "lexer.hpp"

namespace latctl::dbc::detail {

// Name of the message attribute that declares the latctl E2E profile, and its ENUM labels.
inline constexpr std::string_view kE2EAttribute = "LatctlE2EProfile";
inline constexpr std::string_view kE2ENoneLabel = "None";
inline constexpr std::string_view kE2ECrcLabel = "CRC8_SAE_J1850_COUNTER4";
inline constexpr std::size_t kMaxMuxDepth = 16;  // multiplexer -> multiplexer links from any signal

class Parser {
 public:
  Parser(std::string_view text, const std::string& file, bool strict);
  Database run();

 private:
  // Token helpers.
  Token expect_ident(const char* what);
  Token expect_keyword(std::string_view keyword);
  Token expect_string(const char* what);
  Token expect_number(const char* what);
  void expect_punct(char c);
  bool accept_punct(char c);
  [[nodiscard]] bool peek_is_punct(char c);
  [[nodiscard]] bool peek_is_list_ident();  // an identifier that is not a statement keyword
  std::uint64_t parse_uint(const Token& t, std::uint64_t max, const char* what) const;
  double parse_double(const Token& t) const;
  double signed_double(const char* what);
  std::int64_t signed_int(const char* what);
  AttributeValue attribute_value();
  void skip_statement(const Token& start);
  void warn(const Token& at, std::string message);  // in strict mode: DbcError instead
  void warn(std::size_t line, std::size_t column, std::string message);

  // Statements (parser.cpp).
  void statement(const Token& keyword);
  void version();
  void new_symbols(const Token& keyword);
  void bit_timing();
  void nodes();
  void message(const Token& keyword);
  void signal(std::size_t message_index, const Token& keyword);
  void receivers(Signal& s, const Token& unit);

  // Statements (parser_meta.cpp).
  void value_table();
  void comment();
  void attribute_definition(bool relation);
  void attribute_default(bool relation);
  void attribute_value_statement();
  void attribute_relation_value(const Token& keyword);
  void value_descriptions();
  void signal_value_type();
  void signal_group();
  void extended_multiplexing();
  void message_transmitters();
  std::vector<ValueDescription> value_list();

  // Lookups shared by the handlers. nullptr (with a warning) when the reference is unknown.
  Message* message_ref(const Token& id_token);
  Signal* signal_ref(Message& m, const Token& name_token);
  Node* node_ref(const Token& name_token);

  // resolve.cpp
  void resolve();
  void resolve_multiplexing(Message& m);
  void resolve_cycle_time(Message& m, const AttributeDefinition* def);
  void resolve_e2e(Message& m, const AttributeDefinition* def);
  void check_overlaps(const Message& m);

  Lexer lex_;
  Database db_;
  std::unordered_map<std::uint32_t, std::size_t> message_by_file_id_;
  std::unordered_set<std::uint32_t> pseudo_message_ids_;  // VECTOR__INDEPENDENT_SIG_MSG
  std::vector<std::unordered_map<std::string, std::size_t>> signal_by_name_;
  std::unordered_map<std::string, std::size_t> node_by_name_;
  std::unordered_map<std::string, std::size_t> attribute_def_by_name_;
  std::unordered_map<std::string, std::size_t> message_by_name_;
  std::size_t warnings_dropped_ = 0;
  bool strict_ = false;
  bool text_ends_with_newline_ = false;
};

[[nodiscard]] bool is_statement_keyword(std::string_view word);

}  // namespace latctl::dbc::detail
