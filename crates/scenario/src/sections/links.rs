//! `[links]` and `[[links.override]]`: receiver-side impairments per directed link (Sec. 3.1).

use control::links::{Delay, LinkId, LinkModel};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::at::At;
use crate::check;
use crate::error::{ScenarioError, Source};
use crate::value::{Given, NonNegative, NumberOr, Probability};

/// `delay = 0.1` or `delay = { min = 0.05, max = 0.2 }` (seconds).
pub type DelayValue = NumberOr<NonNegative, DelayRange>;

/// `[links]`: what every link does to the messages it carries, unless an override says
/// otherwise.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Links {
    /// A probability: that a message on the link is lost.
    #[serde(default)]
    pub dropout: Probability,
    /// A delay in seconds: a number, or { min, max } for a delay drawn uniformly.
    #[serde(default = "no_delay")]
    pub delay: At<DelayValue>,
    /// The largest extra delay in seconds, drawn uniformly in [0, jitter].
    #[serde(default)]
    pub jitter: NonNegative,
    /// The standard deviation of the noise on received values (Gaussian, per component).
    #[serde(default)]
    pub noise: NonNegative,
    /// Links with impairments of their own; each inherits the keys it does not give.
    #[serde(rename = "override", default, skip_serializing_if = "Vec::is_empty")]
    pub overrides: Vec<At<LinkOverride>>,
    #[serde(skip)]
    built: Built,
}

/// The link models the keys describe, built once when the scenario is read.
#[derive(Debug, Clone, PartialEq)]
struct Built {
    default: LinkModel,
    overrides: Vec<(LinkId, LinkModel)>,
}

impl Default for Built {
    fn default() -> Self {
        Self {
            default: LinkModel::PERFECT,
            overrides: Vec::new(),
        }
    }
}

impl Default for Links {
    fn default() -> Self {
        Self {
            dropout: Probability::known(0.0),
            delay: no_delay(),
            jitter: NonNegative::known(0.0),
            noise: NonNegative::known(0.0),
            overrides: Vec::new(),
            built: Built::default(),
        }
    }
}

fn no_delay() -> At<DelayValue> {
    At::unwritten(NumberOr::Number(NonNegative::known(0.0)))
}

/// `{ min = …, max = … }`: a delay drawn uniformly from a range.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct DelayRange {
    /// The smallest delay in seconds.
    pub min: At<NonNegative>,
    /// The largest delay in seconds.
    pub max: At<NonNegative>,
}

/// `[[links.override]]`: one directed link, with any of the link keys.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct LinkOverride {
    /// The sending agent (1-based).
    pub from: At<i64>,
    /// The receiving agent (1-based).
    pub to: At<i64>,
    /// A probability: that a message on the link is lost.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dropout: Option<Probability>,
    /// A delay in seconds: a number, or { min, max } for a delay drawn uniformly.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub delay: Option<At<DelayValue>>,
    /// The largest extra delay in seconds, drawn uniformly in [0, jitter].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub jitter: Option<NonNegative>,
    /// The standard deviation of the noise on received values (Gaussian, per component).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub noise: Option<NonNegative>,
}

impl Links {
    /// The model of every link without an override.
    pub fn default_model(&self) -> &LinkModel {
        &self.built.default
    }

    /// The model the `[links]` keys themselves give.
    fn written_model(&self) -> LinkModel {
        LinkModel {
            dropout: self.dropout.get(),
            delay: delay(&self.delay),
            jitter_secs: self.jitter.get(),
            noise_std: self.noise.get(),
        }
    }

    /// The links with an override, 0-based, and their models.
    pub fn overrides(&self) -> &[(LinkId, LinkModel)] {
        &self.built.overrides
    }

    /// The model of one directed link.
    pub fn model(&self, link: LinkId) -> &LinkModel {
        self.built
            .overrides
            .iter()
            .find(|(l, _)| *l == link)
            .map_or(&self.built.default, |(_, m)| m)
    }

    /// The delay in seconds when every link has the same fixed delay and no jitter (dropout
    /// and noise may differ); `None` when a delay is random or differs between links.
    pub fn uniform_fixed_delay_secs(&self) -> Option<f64> {
        let fixed = |m: &LinkModel| match m.delay {
            Delay::Fixed { secs } if m.jitter_secs == 0.0 => Some(secs),
            _ => None,
        };
        let secs = fixed(self.default_model())?;
        self.built
            .overrides
            .iter()
            .all(|(_, m)| fixed(m) == Some(secs))
            .then_some(secs)
    }

    /// Checks the delays and the overrides' links for `n` agents, and writes every key an
    /// override inherits into it.
    pub(crate) fn resolve(mut self, n: usize, src: &Source) -> Result<Self, ScenarioError> {
        check_delay(&self.delay, src)?;
        let base = self.written_model();
        let mut built: Vec<(LinkId, LinkModel)> = Vec::with_capacity(self.overrides.len());
        for o in &mut self.overrides {
            let span = o.span();
            let from = check::agent_id(src, &o.from, n, None)?;
            let to = check::agent_id(src, &o.to, n, None)?;
            if from == to {
                return Err(src.error(
                    o.to.span(),
                    format!("from = to = {from}: a link joins two different agents"),
                ));
            }
            let link = LinkId {
                from: from.index(),
                to: to.index(),
            };
            if built.iter().any(|(l, _)| *l == link) {
                return Err(src.error(
                    span,
                    format!(
                        "link {from} → {to} has two [[links.override]] entries: merge them into one"
                    ),
                ));
            }
            let o: &mut LinkOverride = o;
            if let Some(d) = &o.delay {
                check_delay(d, src)?;
            }
            let model = LinkModel {
                dropout: o.dropout.value_or(base.dropout),
                delay: o.delay.as_ref().map_or(base.delay, delay),
                jitter_secs: o.jitter.value_or(base.jitter_secs),
                noise_std: o.noise.value_or(base.noise_std),
            };
            o.dropout.get_or_insert(self.dropout);
            o.delay.get_or_insert_with(|| self.delay.clone());
            o.jitter.get_or_insert(self.jitter);
            o.noise.get_or_insert(self.noise);
            built.push((link, model));
        }
        self.built = Built {
            default: base,
            overrides: built,
        };
        Ok(self)
    }
}

fn delay(v: &At<DelayValue>) -> Delay {
    match &**v {
        NumberOr::Number(secs) => Delay::Fixed { secs: secs.get() },
        NumberOr::Other(r) => Delay::Uniform {
            min_secs: r.min.get(),
            max_secs: r.max.get(),
        },
    }
}

fn check_delay(v: &At<DelayValue>, src: &Source) -> Result<(), ScenarioError> {
    let NumberOr::Other(r) = &**v else {
        return Ok(());
    };
    let (min_secs, max_secs) = (r.min.get(), r.max.get());
    if max_secs < min_secs {
        return Err(src.error(
            r.max.span(),
            format!("delay.max = {max_secs} is below delay.min = {min_secs}: expected min ≤ max"),
        ));
    }
    Ok(())
}
