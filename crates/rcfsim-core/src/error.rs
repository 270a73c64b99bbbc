//! Errors, in layers: building a circuit ([`BuildError`]), running it
//! ([`SimError`]). Every variant names the user's objects (node and
//! component names, simulation time), never matrix indices.

use crate::domain::Domain;
use thiserror::Error;

/// A circuit could not be elaborated: bad topology or parameters. Maps to
/// exit code 2 (bad input).
#[derive(Debug, Error, Clone, PartialEq)]
pub enum BuildError {
    /// Two terminals of different domains meet at one node.
    #[error(
        "domain mismatch at node '{node}': terminal '{first}' is {first_domain}, terminal '{second}' is {second_domain}"
    )]
    DomainMismatch {
        /// The node.
        node: String,
        /// First terminal, `component.terminal`.
        first: String,
        /// Its domain.
        first_domain: Domain,
        /// Second terminal.
        second: String,
        /// Its domain.
        second_domain: Domain,
    },
    /// A component was connected to the wrong number of nodes.
    #[error("component '{component}' has {expected} terminals ({terminals}), but {given} nodes were given")]
    TerminalCount {
        /// Component name.
        component: String,
        /// Its terminal count.
        expected: usize,
        /// The terminal names.
        terminals: String,
        /// Nodes given.
        given: usize,
    },
    /// Two components share a name.
    #[error("duplicate component name '{0}'")]
    DuplicateComponent(String),
    /// A component refers to another that does not exist or lacks what is needed.
    #[error("component '{component}': {message}")]
    Reference {
        /// The referring component.
        component: String,
        /// What is wrong.
        message: String,
    },
    /// A parameter value is not acceptable. `value` is NaN when there is
    /// no value to show (a text where a number belongs, a parameter needed
    /// by another's value): the message then leaves out `= value`.
    #[error("component '{component}': parameter '{param}'{}: {expected}", shown(*value))]
    BadParameter {
        /// Component name.
        component: String,
        /// Parameter name.
        param: String,
        /// The value given.
        value: f64,
        /// What was expected.
        expected: String,
    },
    /// A required parameter was not given.
    #[error("component '{component}': parameter '{param}' is required")]
    MissingParameter {
        /// Component name.
        component: String,
        /// Parameter name.
        param: String,
    },
    /// A node with no path to the reference node.
    #[error(
        "floating node '{node}': no path to the reference node 0 except through current sources or sensing \
         inputs (connected to: {connections})"
    )]
    FloatingNode {
        /// The node.
        node: String,
        /// Its terminal connections, `component.terminal`.
        connections: String,
    },
    /// Nodes that reach the reference only through capacitive branches:
    /// their operating point is undetermined.
    #[error(
        "no DC path to the reference node 0 from {nodes}: only through the capacitive branches of \
         {capacitors}, open at the operating point (expected a resistive path, or UIC on the .tran line to \
         start from initial conditions)"
    )]
    NoDcPath {
        /// The first node of the island (the error is located at it).
        node: String,
        /// The island's nodes, quoted (abbreviated beyond a few).
        nodes: String,
        /// The capacitive components that connect it to the rest.
        capacitors: String,
    },
    /// A loop of ideal across sources.
    #[error("'{component}' closes a loop of {kind} (among: {candidates})")]
    SourceLoop {
        /// The component that closes the loop.
        component: String,
        /// What the loop is made of.
        kind: String,
        /// The components of that kind, one loop among them.
        candidates: String,
    },
    /// A cut-set of through sources and inductors under UIC.
    #[error(
        "node '{node}' is cut off from the reference by inductors and current sources only ({components}): \
         with UIC their initial currents must satisfy KCL exactly; drop UIC or connect the node through \
         another element"
    )]
    CutSet {
        /// A node of the cut-off group.
        node: String,
        /// The components of the cut-set.
        components: String,
    },
    /// The symbolic factorisation found the matrix structurally singular.
    #[error("the circuit is structurally singular at {unknown}: {hint}")]
    StructurallySingular {
        /// The unknown (node or branch) whose equation could not be pivoted.
        unknown: String,
        /// A hint on the usual causes.
        hint: String,
    },
    /// The sparse factorisation ran out of memory or failed otherwise.
    #[error("linear solver setup failed: {0}")]
    Solver(String),
}

/// ` = value` for [`BuildError::BadParameter`]'s message, nothing for NaN
/// (no value to show).
fn shown(value: f64) -> String {
    if value.is_nan() {
        String::new()
    } else {
        format!(" = {value}")
    }
}

/// A simulation failed numerically. Maps to exit code 1.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum SimError {
    /// The system matrix is singular.
    #[error("singular matrix at t = {time:e} s, at {unknown}")]
    Singular {
        /// Simulation time.
        time: f64,
        /// Node or branch unknown involved.
        unknown: String,
    },
    /// A solution value is not finite.
    #[error("non-finite value at t = {time:e} s in {unknown}")]
    NonFinite {
        /// Simulation time.
        time: f64,
        /// Unknown involved.
        unknown: String,
    },
    /// Newton–Raphson did not converge.
    #[error(
        "Newton did not converge at t = {time:e} s after {iterations} iterations; worst unknown {unknown}{}",
        component.as_ref().map(|c| format!(" (component '{c}')")).unwrap_or_default()
    )]
    NewtonFailed {
        /// Simulation time.
        time: f64,
        /// Iterations spent.
        iterations: usize,
        /// Unknown with the largest scaled update.
        unknown: String,
        /// Component whose own convergence test failed, if any.
        component: Option<String>,
    },
    /// The DC operating point could not be found.
    #[error("no DC operating point: {reason}")]
    OperatingPoint {
        /// Why (the last failure after gmin and source stepping).
        reason: String,
    },
    /// The step fell below its minimum.
    #[error("time step too small at t = {time:e} s: h = {step:e} s < hmin = {hmin:e} s ({cause})")]
    StepTooSmall {
        /// Simulation time.
        time: f64,
        /// The step tried.
        step: f64,
        /// The minimum.
        hmin: f64,
        /// What forced the step down (component or unknown names).
        cause: String,
    },
    /// Steps stopped making progress: events or Newton failures cut every
    /// step of a long run to a sliver of the nominal step (a state
    /// switching back and forth, `formulation.md` §7, "No progress").
    #[error(
        "no progress at t = {time:e} s: {culprit} cut {steps} steps since t = {since:e} s, with no step between \
         them of {fraction:e} of the nominal step ({step:e} s) or more"
    )]
    NoProgress {
        /// Simulation time.
        time: f64,
        /// When the run of stalled steps began.
        since: f64,
        /// How many stalled steps.
        steps: usize,
        /// A stalled step is shorter than this fraction of the nominal one.
        fraction: f64,
        /// The nominal step.
        step: f64,
        /// What cut them short (`component 'x' is chattering: its events`).
        culprit: String,
        /// The component to blame, when one is.
        component: Option<String>,
    },
    /// A component reported a failure while loading.
    #[error("component '{component}' at t = {time:e} s: {message}")]
    Component {
        /// Simulation time.
        time: f64,
        /// Component name.
        component: String,
        /// Message.
        message: String,
    },
    /// The output sink failed (disk full …).
    #[error("writing results: {0}")]
    Output(String),
    /// Bad analysis settings.
    #[error("bad analysis settings: {0}")]
    Settings(String),
}

impl SimError {
    /// The simulation time it happened at, when there is one.
    pub fn time(&self) -> Option<f64> {
        use SimError::*;
        match self {
            Singular { time, .. }
            | NonFinite { time, .. }
            | NewtonFailed { time, .. }
            | StepTooSmall { time, .. }
            | NoProgress { time, .. }
            | Component { time, .. } => Some(*time),
            OperatingPoint { .. } | Output(_) | Settings(_) => None,
        }
    }

    /// The component it names, when it names one.
    pub fn component(&self) -> Option<&str> {
        match self {
            SimError::NewtonFailed { component, .. } | SimError::NoProgress { component, .. } => component.as_deref(),
            SimError::Component { component, .. } => Some(component),
            _ => None,
        }
    }

    /// The node or branch unknown it names, when it names one.
    pub fn unknown(&self) -> Option<&str> {
        match self {
            SimError::Singular { unknown, .. }
            | SimError::NonFinite { unknown, .. }
            | SimError::NewtonFailed { unknown, .. } => Some(unknown),
            _ => None,
        }
    }
}

/// Error a component returns from its `load`.
#[derive(Debug, Error, Clone, PartialEq)]
#[error("{0}")]
pub struct ComponentError(pub String);
