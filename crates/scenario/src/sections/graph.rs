//! One graph: its keys — `adjacency` (row = receiver), `kind` with `agents`, or `edges` — and
//! the graph they describe.

use std::borrow::Cow;
use std::ops::Range;

use schemars::{JsonSchema, Schema, SchemaGenerator, json_schema};
use serde::{Deserialize, Serialize};

use topology::Digraph;

use crate::at::At;
use crate::check;
use crate::error::{Invalid, ScenarioError, Source};
use crate::value::{EdgeWeight, Given, NoMore, NonNegative, Positive};

/// A matrix written as rows of numbers.
pub type Matrix = At<Vec<At<Vec<At<NonNegative>>>>>;

/// One entry of `graphs = [ … ]`: the graph keys of `[topology]`, without `agents`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Graph {
    /// A weight σ_ij (0 = no link): the adjacency matrix, row i the links into agent i.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub adjacency: Option<Matrix>,
    /// A graph by its shape: "ring", "bidirectional-ring", "line", "star" or "complete".
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kind: Option<At<GraphKind>>,
    /// The weight of every link of the graph.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub weight: Option<At<Positive>>,
    /// Whether a "line" or "star" has its links both ways.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bidirectional: Option<At<bool>>,
    /// The graph as directed links [from, to, weight]: `to` listens to `from` (1-based).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub edges: Option<At<Vec<At<Edge>>>>,
}

/// One edge `[from, to, weight]` of an edge list, 1-based agents (checked against N); a fourth
/// entry is refused.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(expecting = "an edge [from, to, weight]")]
pub struct Edge(
    pub At<i64>,
    pub At<i64>,
    pub At<EdgeWeight>,
    #[serde(default, skip_serializing)] pub NoMore,
);

impl JsonSchema for Edge {
    fn schema_name() -> Cow<'static, str> {
        "Edge".into()
    }
    fn json_schema(_: &mut SchemaGenerator) -> Schema {
        json_schema!({
            "description": "A directed link [from, to, weight]: agent `to` listens to agent `from` (1-based) with weight σ > 0.",
            "type": "array",
            "items": [
                { "type": "integer", "minimum": 1 },
                { "type": "integer", "minimum": 1 },
                { "type": "number", "exclusiveMinimum": 0 }
            ],
            "minItems": 3,
            "maxItems": 3
        })
    }
}

/// `kind = "ring" | …`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum GraphKind {
    /// Agent i listens to agent i − 1 (1 to N).
    Ring,
    /// Agent i listens to agents i − 1 and i + 1.
    BidirectionalRing,
    /// Agent i listens to agent i − 1, and agent 1 to nobody.
    Line,
    /// Every agent listens to agent 1.
    Star,
    /// Every agent listens to every other.
    Complete,
}

impl GraphKind {
    /// The name as written in the file.
    pub fn name(self) -> &'static str {
        match self {
            GraphKind::Ring => "ring",
            GraphKind::BidirectionalRing => "bidirectional-ring",
            GraphKind::Line => "line",
            GraphKind::Star => "star",
            GraphKind::Complete => "complete",
        }
    }
}

/// The keys that describe one graph, wherever they are written.
#[derive(Debug, Clone, Copy)]
pub(crate) struct GraphKeys<'a> {
    pub adjacency: Option<&'a Matrix>,
    pub kind: Option<&'a At<GraphKind>>,
    pub weight: Option<&'a At<Positive>>,
    pub bidirectional: Option<&'a At<bool>>,
    pub edges: Option<&'a At<Vec<At<Edge>>>>,
}

impl Graph {
    /// The graph keys of this entry.
    pub(crate) fn graph_keys(&self) -> GraphKeys<'_> {
        GraphKeys {
            adjacency: self.adjacency.as_ref(),
            kind: self.kind.as_ref(),
            weight: self.weight.as_ref(),
            bidirectional: self.bidirectional.as_ref(),
            edges: self.edges.as_ref(),
        }
    }
}

/// The keys that can each describe a graph; exactly one must be given.
const FORMS: &str = "`adjacency`, `kind` or `edges`";

/// The number of agents a graph's keys imply by themselves (an adjacency's size), with the span.
pub(crate) fn implied_agents(keys: &GraphKeys) -> Option<(usize, Range<usize>)> {
    keys.adjacency.map(|a| (a.len(), a.span()))
}

/// Builds the graph described by `keys` on `agents` agents (`None` when no `agents = N` was
/// given and none could be implied). `whole` is the span of the table holding the keys,
/// `label` names it in messages ("[topology]", "graph 2 of `graphs`").
pub(crate) fn build(
    keys: &GraphKeys,
    agents: Option<usize>,
    whole: Range<usize>,
    label: &str,
    src: &Source,
) -> Result<Digraph, ScenarioError> {
    let mut forms: Vec<(Range<usize>, &str)> = [
        keys.adjacency.map(|v| (v.span(), "adjacency")),
        keys.kind.map(|v| (v.span(), "kind")),
        keys.edges.map(|v| (v.span(), "edges")),
    ]
    .into_iter()
    .flatten()
    .collect();
    // In file order, so that the error points at the key written second.
    forms.sort_by_key(|(span, _)| span.start);
    match forms.as_slice() {
        [] => Err(src.error(
            whole,
            format!("{label} gives no graph: expected one of {FORMS}"),
        )),
        [_] => build_one(keys, agents, label, src),
        [(_, first), (span, second), ..] => Err(src.error(
            span.clone(),
            format!("{label} gives both `{first}` and `{second}`: give only one of {FORMS}"),
        )),
    }
}

fn build_one(
    keys: &GraphKeys,
    agents: Option<usize>,
    label: &str,
    src: &Source,
) -> Result<Digraph, ScenarioError> {
    if keys.kind.is_none() {
        let stray = [
            keys.weight.map(|v| (v.span(), "weight")),
            keys.bidirectional.map(|v| (v.span(), "bidirectional")),
        ];
        if let Some((span, key)) = stray.into_iter().flatten().next() {
            return Err(src.error(
                span,
                format!("`{key}` applies to `kind = …` only: `adjacency` and `edges` carry their own weights"),
            ));
        }
    }
    if let Some(adjacency) = keys.adjacency {
        return from_adjacency(adjacency, agents, label, src);
    }
    let needs_agents = |span: Range<usize>, what: &str| {
        src.error(
            span,
            format!("{what} needs the number of agents: add `agents = N` to [topology]"),
        )
    };
    if let Some(kind) = keys.kind {
        let n = agents
            .ok_or_else(|| needs_agents(kind.span(), &format!("kind = \"{}\"", kind.name())))?;
        return from_kind(kind, keys, n, src);
    }
    if let Some(edges) = keys.edges {
        let n = agents.ok_or_else(|| needs_agents(edges.span(), "`edges`"))?;
        return from_edges(edges, n, src);
    }
    // Invariant: `build` only calls here with exactly one form present.
    unreachable!("build_one called without a graph form")
}

fn from_adjacency(
    adjacency: &Matrix,
    agents: Option<usize>,
    label: &str,
    src: &Source,
) -> Result<Digraph, ScenarioError> {
    let rows: &Vec<At<Vec<At<crate::value::NonNegative>>>> = adjacency;
    let n = rows.len();
    if n == 0 {
        return Err(src.error(
            adjacency.span(),
            "adjacency = [] has no rows: expected an N×N matrix with N ≥ 1",
        ));
    }
    if let Some(expected) = agents
        && expected != n
    {
        return Err(src.error(
                adjacency.span(),
                format!("{label}: adjacency is {n}×{n} but the topology has {expected} agents: every graph must be on the same agents"),
        ));
    }
    let mut matrix = Vec::with_capacity(n);
    for (i, row) in rows.iter().enumerate() {
        if row.len() != n {
            return Err(src.error(
                row.span(),
                format!(
                    "adjacency row {} has {} entries but there are {n} rows: the matrix must be square (N×N)",
                    i + 1,
                    row.len()
                ),
            ));
        }
        let mut values = Vec::with_capacity(n);
        for (j, v) in row.iter().enumerate() {
            let w = v.get();
            if i == j && w != 0.0 {
                let problem =
                    "is on the diagonal: it must be 0 (an agent's own value is not a link)";
                return Err(src.invalid(v.span(), &Invalid::value(w, problem)));
            }
            values.push(w);
        }
        matrix.push(values);
    }
    Digraph::from_adjacency(&matrix)
        .map_err(|e| src.error(adjacency.span(), format!("adjacency: {e}")))
}

fn from_kind(
    kind: &At<GraphKind>,
    keys: &GraphKeys,
    n: usize,
    src: &Source,
) -> Result<Digraph, ScenarioError> {
    let weight = keys.weight.value_or(1.0);
    let bidirectional = keys.bidirectional.is_some_and(|b| **b);
    if let Some(b) = keys.bidirectional
        && !matches!(**kind, GraphKind::Line | GraphKind::Star)
    {
        return Err(src.error(
                b.span(),
                format!(
                    "`bidirectional` applies to kind = \"line\" or \"star\", not \"{}\" (for a two-way ring use kind = \"bidirectional-ring\")",
                    kind.name()
                ),
        ));
    }
    let built = match **kind {
        GraphKind::Ring => Digraph::ring(n, weight),
        GraphKind::BidirectionalRing => Digraph::bidirectional_ring(n, weight),
        GraphKind::Line => Digraph::line(n, weight),
        GraphKind::Star => Digraph::star(n, weight),
        GraphKind::Complete => Digraph::complete(n, weight),
    };
    let g =
        built.map_err(|e| src.error(kind.span(), format!("kind = \"{}\": {e}", kind.name())))?;
    Ok(if bidirectional { g.bidirectional() } else { g })
}

fn from_edges(edges: &At<Vec<At<Edge>>>, n: usize, src: &Source) -> Result<Digraph, ScenarioError> {
    let mut list: Vec<topology::Edge> = Vec::with_capacity(edges.len());
    for e in edges.iter() {
        let Edge(from, to, weight, _) = &**e;
        let from = check::agent_id(src, from, n, Some("edge sender"))?;
        let to = check::agent_id(src, to, n, Some("edge receiver"))?;
        if from == to {
            return Err(src.error(
                e.span(),
                format!(
                    "edge [{from}, {from}, …] links agent {from} to itself: an agent's own value is not a link (the discrete scheme's α_ii is `self_weight` in [consensus])"
                ),
            ));
        }
        let (from, to) = (from.index(), to.index());
        let weight = weight.get();
        if list.iter().any(|f| f.from == from && f.to == to) {
            return Err(src.error(
                e.span(),
                format!(
                    "edge {} → {} is given twice: give each directed link once",
                    from + 1,
                    to + 1
                ),
            ));
        }
        list.push(topology::Edge { from, to, weight });
    }
    Digraph::new(n, list).map_err(|e| src.error(edges.span(), format!("edges: {e}")))
}
