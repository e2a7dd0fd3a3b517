"""Reads a SeatLab recording with the official `mcap` Python package and decodes every protobuf
message with `mcap-protobuf-support`; prints a JSON summary for tests/record.rs to compare."""
import json
import sys

from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory

path = sys.argv[1]
probe_index = int(sys.argv[2])
factory = DecoderFactory()
decoders = {}
out = {"topics": {}, "schemas": {}, "attachments": [], "metadata": {}, "tf_children": None, "probe": None}
channels_seen = 0
with open(path, "rb") as f:
    reader = make_reader(f)
    summary = reader.get_summary()
    out["chunks"] = len(summary.chunk_indexes)
    for schema, channel, message in reader.iter_messages(log_time_order=True):
        t = channel.topic
        out["topics"][t] = out["topics"].get(t, 0) + 1
        out["schemas"][t] = schema.name if schema else ""
        if channel.message_encoding == "protobuf":
            if channel.id not in decoders:
                decoders[channel.id] = factory.decoder_for(channel.message_encoding, schema)
            msg = decoders[channel.id](message.data)
            if t == "/tf" and out["tf_children"] is None:
                out["tf_children"] = [x.child_frame_id for x in msg.transforms]
            if t == "/channels":
                if channels_seen == probe_index:
                    out["probe"] = {
                        "log_time": message.log_time,
                        "time_s": repr(msg.time_s),
                        "head_acc_vehicle_res": repr(msg.head_acc_vehicle_res),
                    }
                channels_seen += 1
        elif channel.message_encoding == "json":
            json.loads(message.data)
    f.seek(0)
    reader = make_reader(f)
    out["attachments"] = [a.name for a in reader.iter_attachments()]
    out["metadata"] = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
print(json.dumps(out))
