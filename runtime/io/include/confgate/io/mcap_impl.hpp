// Template part of mcap.hpp.
#pragma once

namespace confgate::io::mcap {

template <typename F>
void for_each_message(const std::filesystem::path& path, F&& on_message, std::string* cut) {
  ReaderOptions options;
  options.read_cut_files = cut != nullptr;
  Reader reader(path, options);
  std::map<std::uint16_t, Schema> schemas;
  std::map<std::uint16_t, Channel> channels;
  while (auto record = reader.next()) {
    if (auto* s = std::get_if<Schema>(&*record)) {
      schemas[s->id] = std::move(*s);
    } else if (auto* c = std::get_if<Channel>(&*record)) {
      channels[c->id] = std::move(*c);
    } else if (auto* m = std::get_if<Message>(&*record)) {
      const auto channel = channels.find(m->channel_id);
      if (channel == channels.end())
        throw FormatError(path.string() + ": a message on channel " + std::to_string(m->channel_id) +
                          " before that channel's record");
      const auto schema = schemas.find(channel->second.schema_id);
      on_message(MessageView{channel->second, schema == schemas.end() ? nullptr : &schema->second, *m});
    }
  }
  if (cut) *cut = reader.cut();
}

}  // namespace confgate::io::mcap
