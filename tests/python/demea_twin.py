#!/usr/bin/python3
"""PyTorch twin of DEMEA Studio's DEMEA network (spiral convs by gather + Linear, sparse pooling,
the EDL as one sparse product, the same widths) for timing one training step against the C++ one.

usage: demea_twin.py TEMPLATE [THREADS]   (TEMPLATE as written by tests/bench/bench_nn)
Prints "step_ms <median milliseconds of one Adam step on a batch of 8>" and "step_cpu_ms <the
same in the process's CPU time>" (steadier than wall time on a shared machine)."""
import json
import statistics
import struct
import sys
import time

import numpy as np
import torch

DTYPES = {"F32": np.float32, "F64": np.float64, "I32": np.int32, "I64": np.int64, "U8": np.uint8}


def read_safetensors(path):
    """Tensors by name and the DEMEA metadata document of a safetensors file."""
    with open(path, "rb") as f:
        blob = f.read()
    (length,) = struct.unpack("<Q", blob[:8])
    header = json.loads(blob[8:8 + length])
    data = blob[8 + length:]
    meta = json.loads(header.pop("__metadata__")["demea"])
    tensors = {}
    for name, entry in header.items():
        begin, end = entry["data_offsets"]
        tensors[name] = np.frombuffer(data[begin:end], dtype=DTYPES[entry["dtype"]]).reshape(entry["shape"])
    return tensors, meta


def sparse(index, values, shape):
    i = torch.from_numpy(index.astype(np.int64).T.copy())
    v = torch.from_numpy(np.asarray(values, dtype=np.float32).reshape(-1).copy())
    return torch.sparse_coo_tensor(i, v, shape).coalesce()


def selection(kept, columns):
    """The down-sampling matrix: row j picks vertex kept[j] of the finer level."""
    kept = kept.reshape(-1).astype(np.int64)
    return sparse(np.stack([np.arange(len(kept)), kept], 1), np.ones(len(kept)), (len(kept), columns))


def sparse_apply(matrix, x):
    b, n, f = x.shape
    y = torch.sparse.mm(matrix, x.permute(1, 0, 2).reshape(n, b * f))
    return y.view(matrix.shape[0], b, f).permute(1, 0, 2)


class SpiralConv(torch.nn.Module):
    def __init__(self, spirals, fin, fout):
        super().__init__()
        self.vertices, self.length = spirals.shape
        self.register_buffer("indices", torch.from_numpy(spirals.astype(np.int64).reshape(-1).copy()))
        self.linear = torch.nn.Linear(self.length * fin, fout)

    def forward(self, x):
        b, _, f = x.shape
        padded = torch.cat([x, x.new_zeros(b, 1, f)], 1)
        gathered = padded.index_select(1, self.indices).view(b, self.vertices, self.length * f)
        return self.linear(gathered)


def euler_to_rotation(a):
    ca, sa = a[..., 0].cos(), a[..., 0].sin()
    cb, sb = a[..., 1].cos(), a[..., 1].sin()
    cc, sc = a[..., 2].cos(), a[..., 2].sin()
    entries = torch.stack([cc * cb, cc * sb * sa - sc * ca, cc * sb * ca + sc * sa,
                           sc * cb, sc * sb * sa + cc * ca, sc * sb * ca - cc * sa,
                           -sb, cb * sa, cb * ca], -1)
    return entries.view(*a.shape[:-1], 3, 3)


def deformation_matrix(vertices, nodes, skin_nodes, skin_weights):
    """A (3N x 12L) with vec(V') = A q + vec(V), q_l = (vec(R_l - I), t_l), as engine/src/nn/edl.cpp."""
    n, k = skin_nodes.shape
    rows, cols, vals = [], [], []
    offsets = vertices[:, None, :] - nodes[skin_nodes]  # [N, k, 3]
    i = np.repeat(np.arange(n), k)
    l = skin_nodes.reshape(-1).astype(np.int64)
    w = skin_weights.reshape(-1)
    off = offsets.reshape(-1, 3)
    for r in range(3):
        for c in range(3):
            rows.append(3 * i + r); cols.append(12 * l + 3 * r + c); vals.append(w * off[:, c])
        rows.append(3 * i + r); cols.append(12 * l + 9 + r); vals.append(w)
    index = np.stack([np.concatenate(rows), np.concatenate(cols)], 1)
    return sparse(index, np.concatenate(vals), (3 * n, 12 * len(nodes)))


class Demea(torch.nn.Module):
    def __init__(self, t, meta, latent=32, encoder_widths=(16, 32, 64, 128), decoder_widths=(128, 64, 32, 32, 16),
                 scale=0.2):
        super().__init__()
        levels = meta["template"]["levels"]
        graph_level = meta["template"]["graph_level"]
        top = len(levels) - 1
        vertices = t["template.vertices"]
        self.register_buffer("mean", torch.from_numpy(vertices.astype(np.float32)))
        self.scale = scale
        spirals = [t[f"template.level{k}.spirals"] for k in range(top + 1)]
        down = [selection(t[f"template.level{k}.kept"], levels[k]) for k in range(top)]
        up = [sparse(t[f"template.level{k}.up.indices"], t[f"template.level{k}.up.values"],
                     (levels[k], levels[k + 1])) for k in range(top)]
        self.down, self.up = down, up
        self.encoder = torch.nn.ModuleList()
        width = 3
        for k in range(top):
            self.encoder.append(SpiralConv(spirals[k], width, encoder_widths[k]))
            width = encoder_widths[k]
        self.top_size = levels[top]
        self.encoder_fc = torch.nn.Linear(self.top_size * width, latent)
        self.decoder_fc = torch.nn.Linear(latent, self.top_size * decoder_widths[0])
        # (up matrix or None, conv, elu) as plan_decoder lays out DEMEA: upsample to the graph level,
        # two refinement convs there, then the final 6-channel conv.
        self.decoder_plan = []
        self.decoder = torch.nn.ModuleList()
        width = decoder_widths[0]
        for level in range(top - 1, graph_level - 1, -1):
            out = decoder_widths[top - level]
            self.decoder.append(SpiralConv(spirals[level], width, out))
            self.decoder_plan.append((up[level], True))
            width = out
        for _ in range(2):
            self.decoder.append(SpiralConv(spirals[graph_level], width, width))
            self.decoder_plan.append((None, True))
        self.decoder.append(SpiralConv(spirals[graph_level], width, 6))
        self.decoder_plan.append((None, False))

        node_vertex = t["template.graph.node_vertex"].reshape(-1).astype(np.int64)
        nodes = vertices[node_vertex]
        self.register_buffer("nodes", torch.from_numpy(nodes.astype(np.float32)))
        self.edl = deformation_matrix(vertices, nodes, t["template.skinning.nodes"], t["template.skinning.weights"])

    def encode(self, x):
        x = (x - self.mean) / self.scale
        for k, conv in enumerate(self.encoder):
            x = sparse_apply(self.down[k], torch.nn.functional.elu(conv(x)))
        return torch.nn.functional.elu(self.encoder_fc(x.reshape(x.shape[0], -1)))

    def decode(self, z):
        x = torch.nn.functional.elu(self.decoder_fc(z)).view(z.shape[0], self.top_size, -1)
        for conv, (up, elu) in zip(self.decoder, self.decoder_plan):
            if up is not None:
                x = sparse_apply(up, x)
            x = conv(x)
            if elu:
                x = torch.nn.functional.elu(x)
        b, nodes = x.shape[0], x.shape[1]
        translations = x[..., 3:6] * self.scale
        rotations = euler_to_rotation(x[..., 0:3])
        q = torch.cat([(rotations - torch.eye(3)).reshape(b, nodes, 9), translations], 2).reshape(b, nodes * 12).t()
        return torch.sparse.mm(self.edl, q).t().reshape(b, -1, 3) + self.mean


def training_batch(vertices):
    base = torch.from_numpy(vertices.astype(np.float32))
    samples = []
    for k in range(8):
        s = base.clone()
        s[:, 0] *= 1.0 + 0.02 * k
        s[:, 2] += 0.03 * torch.sin(base[:, 1] * (1.0 + 0.3 * k))
        samples.append(s)
    return torch.stack(samples)


def main():
    threads = int(sys.argv[2]) if len(sys.argv) > 2 else 1
    torch.set_num_threads(threads)
    torch.manual_seed(1)
    t, meta = read_safetensors(sys.argv[1])
    net = Demea(t, meta)
    optimiser = torch.optim.Adam(net.parameters(), lr=1e-4, betas=(0.9, 0.999), eps=1e-8)
    batch = training_batch(t["template.vertices"])

    def step():
        loss = (net.decode(net.encode(batch)) - batch).abs().sum(-1).mean()
        optimiser.zero_grad()
        loss.backward()
        optimiser.step()
        return loss.item()

    for _ in range(2):
        step()
    times, cpu_times = [], []
    for _ in range(20):
        begin, cpu_begin = time.perf_counter(), time.process_time()
        step()
        times.append(1000 * (time.perf_counter() - begin))
        cpu_times.append(1000 * (time.process_time() - cpu_begin))
    print(f"torch {torch.__version__}, {threads} thread(s), {sum(p.numel() for p in net.parameters())} parameters")
    print(f"step_ms {statistics.median(times):.3f}")
    print(f"step_cpu_ms {statistics.median(cpu_times):.3f}")


if __name__ == "__main__":
    main()
