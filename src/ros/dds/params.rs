//! The parameter services of the DDS backend: the six `rcl_interfaces`
//! services `ros2 param` calls (list, get, get types, set, set
//! atomically, describe), under the node's name, answered from the node's
//! [`Params`] when the tick loop polls (no spinner thread).

use ros2_client::parameters::raw;
use ros2_client::qos::History;
use ros2_client::rcl_interfaces as rcl;
use ros2_client::{Name, Node as RosNode, QosProfile, Server, ServiceMapping, ServiceTypeName};

use super::{DdsConfig, err};
use crate::ros::params::{ParamValue, Params};

/// The rcl_interfaces services a node answers `ros2 param` with.
pub(super) struct ParamServers {
    list: Server<rcl::ListParametersRequest, rcl::ListParametersResponse>,
    get: Server<rcl::GetParametersRequest, rcl::GetParametersResponse>,
    types: Server<rcl::GetParameterTypesRequest, rcl::GetParameterTypesResponse>,
    set: Server<rcl::SetParametersRequest, rcl::SetParametersResponse>,
    atomically: Server<rcl::SetParametersRequest, rcl::SetParametersAtomicallyResponse>,
    describe: Server<rcl::DescribeParametersRequest, rcl::DescribeParametersResponse>,
}

/// A parameter's value as rcl_interfaces carries it.
fn raw_value(v: &ParamValue) -> raw::ParameterValue {
    let mut r = raw::ParameterValue {
        ptype: v.type_id(),
        boolean_value: false,
        int_value: 0,
        double_value: 0.0,
        string_value: String::new(),
        byte_array: Vec::new(),
        bool_array: Vec::new(),
        int_array: Vec::new(),
        double_array: Vec::new(),
        string_array: Vec::new(),
    };
    match v {
        ParamValue::Bool(b) => r.boolean_value = *b,
        ParamValue::Int(i) => r.int_value = *i,
        ParamValue::Double(d) => r.double_value = *d,
        ParamValue::Text(t) => r.string_value = t.clone(),
    }
    r
}

/// An rcl_interfaces value as ours (`None`: an array or not set).
fn value_of(r: &raw::ParameterValue) -> Option<ParamValue> {
    match r.ptype {
        1 => Some(ParamValue::Bool(r.boolean_value)),
        2 => Some(ParamValue::Int(r.int_value)),
        3 => Some(ParamValue::Double(r.double_value)),
        4 => Some(ParamValue::Text(r.string_value.clone())),
        _ => None,
    }
}

/// Most requests answered per service per poll.
const MAX_REQUESTS: usize = 16;

impl ParamServers {
    /// The six services under the node's name.
    pub(super) fn open(node: &mut RosNode, cfg: &DdsConfig) -> Result<ParamServers, String> {
        let ns = cfg.namespace.trim_end_matches('/');
        let base = format!("{ns}/{}", cfg.name);
        let service_qos = QosProfile::publisher_default().history(History::KeepLast { depth: 10 });
        macro_rules! server {
            ($name:literal, $ty:literal) => {
                node.create_server(
                    ServiceMapping::Enhanced,
                    &Name::new(&base, $name).map_err(err)?,
                    &ServiceTypeName::new("rcl_interfaces", $ty),
                    service_qos.clone(),
                    service_qos.clone(),
                )
                .map_err(err)?
            };
        }
        Ok(ParamServers {
            list: server!("list_parameters", "ListParameters"),
            get: server!("get_parameters", "GetParameters"),
            types: server!("get_parameter_types", "GetParameterTypes"),
            set: server!("set_parameters", "SetParameters"),
            atomically: server!("set_parameters_atomically", "SetParametersAtomically"),
            describe: server!("describe_parameters", "DescribeParameters"),
        })
    }

    /// Answer what is waiting.
    pub(super) fn serve(&self, params: &mut Params, changed: &mut Vec<String>) {
        let set_one = |params: &mut Params, changed: &mut Vec<String>, p: &raw::Parameter| {
            let result = match value_of(&p.value) {
                Some(v) => params.set(&p.name, v),
                None => Err(format!("`{}` takes no array", p.name)),
            };
            if result.is_ok() {
                changed.push(p.name.clone());
            }
            raw::SetParametersResult {
                successful: result.is_ok(),
                reason: result.err().unwrap_or_default(),
            }
        };
        for _ in 0..MAX_REQUESTS {
            let Ok(Some((id, rq))) = self.list.receive_request() else {
                break;
            };
            let result = rcl::ListParametersResult {
                names: params.names(&rq.prefixes),
                prefixes: Vec::new(),
            };
            let _ = self.list.send_response(id, rcl::ListParametersResponse { result });
        }
        for _ in 0..MAX_REQUESTS {
            let Ok(Some((id, rq))) = self.get.receive_request() else {
                break;
            };
            let values = rq
                .names
                .iter()
                .map(|n| params.get(n).map_or_else(raw_value_unset, |p| raw_value(&p.value)))
                .collect();
            let _ = self.get.send_response(id, rcl::GetParametersResponse { values });
        }
        for _ in 0..MAX_REQUESTS {
            let Ok(Some((id, rq))) = self.types.receive_request() else {
                break;
            };
            let values = rq
                .names
                .iter()
                .map(|n| params.get(n).map_or(0, |p| p.value.type_id()))
                .collect();
            let _ = self.types.send_response(id, rcl::GetParameterTypesResponse { values });
        }
        for _ in 0..MAX_REQUESTS {
            let Ok(Some((id, rq))) = self.set.receive_request() else {
                break;
            };
            let results = rq.parameter.iter().map(|p| set_one(params, changed, p)).collect();
            let _ = self.set.send_response(id, rcl::SetParametersResponse { results });
        }
        for _ in 0..MAX_REQUESTS {
            let Ok(Some((id, rq))) = self.atomically.receive_request() else {
                break;
            };
            // All or none: tried on a copy first.
            let mut trial = params.clone();
            let mut trial_changed = Vec::new();
            let failed = rq
                .parameter
                .iter()
                .map(|p| set_one(&mut trial, &mut trial_changed, p))
                .find(|r| !r.successful);
            let result = match failed {
                Some(r) => r,
                None => {
                    *params = trial;
                    changed.extend(trial_changed);
                    raw::SetParametersResult {
                        successful: true,
                        reason: String::new(),
                    }
                }
            };
            let _ = self
                .atomically
                .send_response(id, rcl::SetParametersAtomicallyResponse { result });
        }
        for _ in 0..MAX_REQUESTS {
            let Ok(Some((id, rq))) = self.describe.receive_request() else {
                break;
            };
            let values = rq
                .names
                .iter()
                .map(|n| {
                    let p = params.get(n);
                    raw::ParameterDescriptor {
                        name: n.clone(),
                        r#type: p.map_or(0, |p| p.value.type_id()),
                        description: p.map(|p| p.description.clone()).unwrap_or_default(),
                        additional_constraints: String::new(),
                        read_only: p.is_none_or(|p| p.read_only),
                        dynamic_typing: false,
                        floating_point_range: Vec::new(),
                        integer_range: Vec::new(),
                    }
                })
                .collect();
            let _ = self
                .describe
                .send_response(id, rcl::DescribeParametersResponse { values });
        }
    }
}

/// A value of type NOT_SET (the answer for an unknown name).
fn raw_value_unset() -> raw::ParameterValue {
    let mut r = raw_value(&ParamValue::Bool(false));
    r.ptype = 0;
    r
}
